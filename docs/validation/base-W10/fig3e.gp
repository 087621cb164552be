# fig3e.gp: Figure 3E: normal stresses σ_{xx} (solid), σ_{yy} (dashed), σ_{zz} (dotted), log axis, job 2 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 2 of final.db; the numbers are in fig3e.dat.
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
  set title "Figure 3E: normal stresses σ_{xx} (solid), σ_{yy} (dashed), σ_{zz} (dotted), log axis\n{/*0.85 job 2 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "x"
  set ylabel "σ"
  set logscale y
  set format y "10^{%L}"
  set yrange [0.0075219:225.657]
  set xrange [0:61.4577]
  plot \
    'fig3e.dat' index 0 using 1:2 with lines lw 2 lc rgb "#d000d0" title "s = 0", \
    '' index 0 using 1:3 with lines lw 2 dt 2 lc rgb "#d000d0" notitle, \
    '' index 0 using 1:4 with lines lw 2 dt 3 lc rgb "#d000d0" notitle, \
    'fig3e.dat' index 1 using 1:2 with lines lw 2 lc rgb "#e00000" title "L = 5.91 (s = 10.5)", \
    '' index 1 using 1:3 with lines lw 2 dt 2 lc rgb "#e00000" notitle, \
    '' index 1 using 1:4 with lines lw 2 dt 3 lc rgb "#e00000" notitle, \
    'fig3e.dat' index 2 using 1:2 with lines lw 2 lc rgb "#00a000" title "L = 12.4 (s = 16)", \
    '' index 2 using 1:3 with lines lw 2 dt 2 lc rgb "#00a000" notitle, \
    '' index 2 using 1:4 with lines lw 2 dt 3 lc rgb "#00a000" notitle, \
    'fig3e.dat' index 3 using 1:2 with lines lw 2 lc rgb "#0000e0" title "L = 19.1 (s = 23)", \
    '' index 3 using 1:3 with lines lw 2 dt 2 lc rgb "#0000e0" notitle, \
    '' index 3 using 1:4 with lines lw 2 dt 3 lc rgb "#0000e0" notitle, \
    'fig3e.dat' index 4 using 1:2 with lines lw 2 lc rgb "#000000" title "L = 23.8 (s = 30)", \
    '' index 4 using 1:3 with lines lw 2 dt 2 lc rgb "#000000" notitle, \
    '' index 4 using 1:4 with lines lw 2 dt 3 lc rgb "#000000" notitle, \
    keyentry with lines lw 2 dt 1 lc rgb "#555555" title "σ_{xx}", \
    keyentry with lines lw 2 dt 2 lc rgb "#555555" title "σ_{yy}", \
    keyentry with lines lw 2 dt 3 lc rgb "#555555" title "σ_{zz}", \
    NaN notitle
  unset multiplot
  unset output
}
