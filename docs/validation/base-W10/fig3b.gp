# fig3b.gp: Figure 3B: plug length L against piston displacement s, job 2 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 2 of final.db; the numbers are in fig3b.dat.
# Redraw (after editing): gnuplot fig3b.gp in this folder writes fig3b.png and fig3b.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig3b.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set title "Figure 3B: plug length L(s)\n{/*0.85 job 2 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "s"
  set ylabel "L"
  set key top left
  set xrange [0:30.6]
  set yrange [0:30.9416]
  plot 'fig3b.dat' index 0 using 1:2 with points pt 7 ps 1 lc rgb "black" title "L (φ last ≥ 0.9)", \
    '' index 1 using 1:2 with lines lw 2 lc rgb "#00b0d8" title "fit over 2D ≤ L ≤ 10D, slope 0.922", \
    '' index 2 using 1:2 with lines lw 2 dt 2 lc rgb "#555555" title "φ_0/(1 − φ_0) = 1", \
    '' index 3 using 1:2 with points pt 6 ps 0.8 lc rgb "#888888" title "L of the straight-line front fit"
  unset multiplot
  unset output
}
