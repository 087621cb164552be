# fig5.gp: Figure 5: descriptors against the gap spacing D, sweep val-gap
# Written by grainpress report from sweep val-gap of docs/validation/validation-sweeps.db; the numbers are in fig5.dat.
# Redraw (after editing): gnuplot fig5.gp in this folder writes fig5.png and fig5.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 1100,880 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1100,880 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig5.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set multiplot layout 2,2 title "Figure 5: sweep val-gap, against the gap spacing D" font ",13"
  set xrange [0.16:8.84]
  set xlabel "D"
  set key top left
  set autoscale y
  unset label 1
  set title "(A) plug solid fraction ν_m"
  set ylabel "ν_m"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  plot 'fig5.dat' using 1:3 with points pt 7 ps 1.5 lw 1.5 lc rgb "black" title ""
  set autoscale y
  unset label 1
  set title "(B) front angle θ (mean ± sd over 2D ≤ L ≤ 10D)"
  set ylabel "θ (degrees)"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  set yrange [0:*]
  plot 'fig5.dat' using 1:4:5 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title ""
  set autoscale y
  unset label 1
  set title "(C) Janssen coefficients"
  set ylabel "K"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  set yrange [0:*]
  plot 'fig5.dat' using 1:6:7 with yerrorbars pt 2 ps 1.5 lw 1.5 lc rgb "#0000d0" title "K_z fitted (σ_n^p)", \
    '' using 1:8:9 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title "K_z measured", \
    '' using 1:10:11 with yerrorbars pt 9 ps 1.5 lw 1.5 lc rgb "#d00000" title "K_y measured"
  set autoscale y
  unset label 1
  set title "(D) threshold stress σ_T"
  set ylabel "σ_T"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  plot 'fig5.dat' using 1:12:13 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title "measured σ_{xx}(L)", \
    '' using 1:14 with points pt 2 ps 1.5 lw 1.5 lc rgb "#0000d0" title "predicted"
  unset multiplot
  unset output
}
