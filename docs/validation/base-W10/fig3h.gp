# fig3h.gp: Figure 3H: K_z = (σ_{zz} − ρ_p ν g D / 2) / σ_{xx}, job 2 (D = 5, φ_0 = 0.5, I = 0.01)
# Written by grainpress report from job 2 of final.db; the numbers are in fig3h.dat.
# Redraw (after editing): gnuplot fig3h.gp in this folder writes fig3h.png and fig3h.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 720,540 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig3h.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set title "Figure 3H: K_z = (σ_{zz} − ρ_p ν g D / 2) / σ_{xx}\n{/*0.85 job 2 (D = 5, φ_0 = 0.5, I = 0.01)}"
  set xlabel "x"
  set ylabel "K_z"
  set yrange [0:1.6]
  set xrange [0:61.4577]
  plot \
    'fig3h.dat' index 0 using 1:2 with lines lw 2 lc rgb "#d000d0" title "s = 0", \
    'fig3h.dat' index 1 using 1:2 with lines lw 2 lc rgb "#e00000" title "L = 5.91 (s = 10.5)", \
    'fig3h.dat' index 2 using 1:2 with lines lw 2 lc rgb "#00a000" title "L = 12.4 (s = 16)", \
    'fig3h.dat' index 3 using 1:2 with lines lw 2 lc rgb "#0000e0" title "L = 19.1 (s = 23)", \
    'fig3h.dat' index 4 using 1:2 with lines lw 2 lc rgb "#000000" title "L = 23.8 (s = 30)", \
    NaN notitle
  unset multiplot
  unset output
}
