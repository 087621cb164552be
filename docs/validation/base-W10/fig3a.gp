# fig3a.gp: Figure 3A: normalised packing fraction φ(x) at five plug lengths, front fits and L, job 2 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 2 of final.db; the numbers are in fig3a.dat.
# Redraw (after editing): gnuplot fig3a.gp in this folder writes fig3a.png and fig3a.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig3a.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set title "Figure 3A: normalised packing fraction φ = ν / ν_m\n{/*0.85 job 2 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "x"
  set ylabel "φ"
  set yrange [0:1.25]
  set xrange [0:61.4577]
  set key bottom left
  plot \
    'fig3a.dat' index 0 using 1:2 with lines lw 2 lc rgb "#d000d0" title "s = 0", \
    'fig3a.dat' index 3 using 1:2 with lines lw 2 lc rgb "#e00000" title "L = 5.91 (s = 10.5)", \
    '' index 4 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" title "front fit", \
    '' index 5 using 1:2 with points pt 7 ps 1.4 lc rgb "#e00000" notitle, \
    keyentry with points pt 7 ps 1.4 lc rgb "#555555" title "L (φ last ≥ 0.9)", \
    'fig3a.dat' index 6 using 1:2 with lines lw 2 lc rgb "#00a000" title "L = 12.4 (s = 16)", \
    '' index 7 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" notitle, \
    '' index 8 using 1:2 with points pt 7 ps 1.4 lc rgb "#00a000" notitle, \
    'fig3a.dat' index 9 using 1:2 with lines lw 2 lc rgb "#0000e0" title "L = 19.1 (s = 23)", \
    '' index 10 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" notitle, \
    '' index 11 using 1:2 with points pt 7 ps 1.4 lc rgb "#0000e0" notitle, \
    'fig3a.dat' index 12 using 1:2 with lines lw 2 lc rgb "#000000" title "L = 23.8 (s = 30)", \
    '' index 13 using 1:2 with lines lw 2 dt 2 lc rgb "#00b0d8" notitle, \
    '' index 14 using 1:2 with points pt 7 ps 1.4 lc rgb "#000000" notitle, \
    0.500537 with lines dt 3 lc rgb "#888888" title "φ_0 = 0.501"
  unset multiplot
  unset output
}
