# fig3e.gp: Figure 3E: normal stresses σ_{xx} (solid), σ_{yy} (dashed), σ_{zz} (dotted), log axis, job 1 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 1 of v3.db; the numbers are in fig3e.dat.
# Redraw (after editing): gnuplot fig3e.gp in this folder writes fig3e.png and fig3e.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig3e.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set title "Figure 3E: normal stresses σ_{xx} (solid), σ_{yy} (dashed), σ_{zz} (dotted), log axis\n{/*0.85 job 1 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "x"
  set ylabel "σ"
  set logscale y
  set format y "10^{%L}"
  set yrange [0.0105568:316.704]
  set xrange [0:59.5458]
  plot \
    'fig3e.dat' index 0 using 1:2 with lines lw 2 lc rgb "#d000d0" title "s = 0", \
    '' index 0 using 1:3 with lines lw 2 dt 2 lc rgb "#d000d0" notitle, \
    '' index 0 using 1:4 with lines lw 2 dt 3 lc rgb "#d000d0" notitle, \
    'fig3e.dat' index 1 using 1:2 with lines lw 2 lc rgb "#e00000" title "L = 5.96 (s = 12)", \
    '' index 1 using 1:3 with lines lw 2 dt 2 lc rgb "#e00000" notitle, \
    '' index 1 using 1:4 with lines lw 2 dt 3 lc rgb "#e00000" notitle, \
    'fig3e.dat' index 2 using 1:2 with lines lw 2 lc rgb "#00a000" title "L = 11.9 (s = 17.5)", \
    '' index 2 using 1:3 with lines lw 2 dt 2 lc rgb "#00a000" notitle, \
    '' index 2 using 1:4 with lines lw 2 dt 3 lc rgb "#00a000" notitle, \
    'fig3e.dat' index 3 using 1:2 with lines lw 2 lc rgb "#0000e0" title "L = 18.2 (s = 22.5)", \
    '' index 3 using 1:3 with lines lw 2 dt 2 lc rgb "#0000e0" notitle, \
    '' index 3 using 1:4 with lines lw 2 dt 3 lc rgb "#0000e0" notitle, \
    'fig3e.dat' index 4 using 1:2 with lines lw 2 lc rgb "#000000" title "L = 23.7 (s = 30)", \
    '' index 4 using 1:3 with lines lw 2 dt 2 lc rgb "#000000" notitle, \
    '' index 4 using 1:4 with lines lw 2 dt 3 lc rgb "#000000" notitle, \
    keyentry with lines lw 2 dt 1 lc rgb "#555555" title "σ_{xx}", \
    keyentry with lines lw 2 dt 2 lc rgb "#555555" title "σ_{yy}", \
    keyentry with lines lw 2 dt 3 lc rgb "#555555" title "σ_{zz}", \
    NaN notitle
  unset multiplot
  unset output
}
