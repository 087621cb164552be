# fig3d.gp: Figure 3D: normal stress on the piston σ_n^p(s), log axis, with the fitted model, job 3 (D = 4, φ_0 = 0.5, I = 0.1)
# Written by grainpress report from job 3 of grainpress-demo.db; the numbers are in fig3d.dat.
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
  set title "Figure 3D: normal stress on the piston σ_n^p\n{/*0.85 job 3 (D = 4, φ_0 = 0.5, I = 0.1)}"
  set xlabel "s"
  set ylabel "σ_n^p"
  set logscale y
  set format y "10^{%L}"
  set key top left
  set xrange [0:18.36]
  set yrange [0.0921518:253.099]
  plot 'fig3d.dat' index 0 using 1:2 with linespoints pt 7 ps 0.6 lw 1.5 lc rgb "black" title "measured", \
    '' index 1 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" title "model, K_z = 0.41 ± 0.039 (fit for L ≥ 2D)", \
    '' index 2 using 1:2 with lines lw 1.5 dt 3 lc rgb "#d06000" title "with measured σ_T, K_z = 0.534 ± 0.034"
  unset multiplot
  unset output
}
