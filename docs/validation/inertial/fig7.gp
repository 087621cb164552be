# fig7.gp: Figure 7: descriptors against the inertial number I, sweep val-inertial [4 of 9 jobs done, drawn from those]
# Written by grainpress report from sweep val-inertial of docs/validation/validation.db; the numbers are in fig7.dat.
# Redraw (after editing): gnuplot fig7.gp in this folder writes fig7.png and fig7.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 1500,880 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1500,880 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig7.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set multiplot layout 2,3 title "Figure 7: sweep val-inertial, against the inertial number I [4 of 9 jobs done, drawn from those]" font ",13"
  set logscale x
  set xrange [0.015:2]
  set xlabel "I"
  set key top left
  set autoscale y
  unset label 1
  set title "(A) plug solid fraction ν_m"
  set ylabel "ν_m"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  plot 'fig7.dat' using 1:3 with points pt 7 ps 1.5 lw 1.5 lc rgb "black" title ""
  set autoscale y
  unset label 1
  set title "(B) front angle θ (mean ± sd over 2D ≤ L ≤ 10D)"
  set ylabel "θ (degrees)"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  set yrange [0:*]
  plot 'fig7.dat' using 1:4:5 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title ""
  set autoscale y
  unset label 1
  set title "(C) slope of L(s) against incompressibility"
  set ylabel "dL/ds"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  set yrange [0:*]
  plot 'fig7.dat' using 1:20:21 with filledcurves fc rgb "#99ccee" fs transparent solid 0.5 title "φ_0/(1 − φ_0) ± sd", \
    '' using 1:17 with lines lc rgb "#3388bb" notitle, \
    '' using 1:15:16 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title "measured slope"
  set autoscale y
  unset label 1
  set title "(D) Janssen coefficients"
  set ylabel "K"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  set yrange [0:*]
  plot 'fig7.dat' using 1:6:7 with yerrorbars pt 2 ps 1.5 lw 1.5 lc rgb "#0000d0" title "K_z fitted (σ_n^p)", \
    '' using 1:18:19 with yerrorbars pt 1 ps 1.5 lw 1.5 lc rgb "#d06000" title "K_z fitted, measured σ_T", \
    '' using 1:8:9 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title "K_z measured", \
    '' using 1:10:11 with yerrorbars pt 9 ps 1.5 lw 1.5 lc rgb "#d00000" title "K_y measured"
  set autoscale y
  unset label 1
  set title "(E) threshold stress σ_T"
  set ylabel "σ_T"
  set offsets 0, 0, graph 0.35, 0
  set key top left opaque
  plot 'fig7.dat' using 1:12:13 with yerrorbars pt 7 ps 1.5 lw 1.5 lc rgb "black" title "measured σ_{xx}(L)", \
    '' using 1:14 with points pt 2 ps 1.5 lw 1.5 lc rgb "#0000d0" title "predicted"
  unset multiplot
  unset output
}
