# fig3d.gp: Figure 3D: normal stress on the piston σ_n^p(s), log axis, with the fitted model, job 2 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 2 of final.db; the numbers are in fig3d.dat.
# Redraw (after editing): gnuplot fig3d.gp in this folder writes fig3d.png and fig3d.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig3d.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set title "Figure 3D: normal stress on the piston σ_n^p\n{/*0.85 job 2 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "s"
  set ylabel "σ_n^p"
  set logscale y
  set format y "10^{%L}"
  set key top left
  set xrange [0:30.6]
  set yrange [0.0781613:255.591]
  plot 'fig3d.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 lw 1.5 lc rgb "black" title "measured", \
    '' index 1 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" title "model, K_z = 0.372 ± 0.016 (fit for L ≥ 2D)"
  unset multiplot
  unset output
}
