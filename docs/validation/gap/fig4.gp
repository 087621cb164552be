# fig4.gp: Figure 4: side views at L = 4D (or the nearest frame) for each gap, sweep val-gap
# Written by grainpress report from sweep val-gap of docs/validation/validation-sweeps.db; the numbers are in fig4.dat.
# Redraw (after editing): gnuplot fig4.gp in this folder writes fig4.png and fig4.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 1200,678 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1200,678 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig4.".out
  reset
  set encoding utf8
  set key top right spacing 1.1 samplen 2.5
  set grid lc rgb "#dddddd"
  set palette defined (0 "#3a2410", 0.5 "#a0622a", 1 "#f6d6a0")
  set cbrange [0.5:1]
  unset colorbox
  unset key
  unset grid
  set size ratio -1
  set ytics 1
  set xtics out nomirror
  set multiplot layout 4,1 title "Figure 4: sweep val-gap, side views near L = 4D\n{/*0.85 x from the piston face (left) against z; grains coloured by diameter, darker smaller; red line: L}" margins 0.06,0.98,0.0811,0.8968 spacing 0,0.0914
  unset object
  unset arrow
  set title "job 10, D = 2: s = 12, L = 9 = 4.5 D" offset 0,-0.6
  set xrange [-1.5:22.5]
  set yrange [0:2]
  set object 1 rect from -1.5,0 to 0,2 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 22,0 to 22.5,2 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 9.00414,0 to 9.00414,2 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig4.dat' index 0 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "job 11, D = 3: s = 18, L = 12.7 = 4.2 D" offset 0,-0.6
  set xrange [-1.5:33.5]
  set yrange [0:3]
  set object 1 rect from -1.5,0 to 0,3 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 33,0 to 33.5,3 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 12.6537,0 to 12.6537,3 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig4.dat' index 1 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "job 12, D = 1: s = 3, L = 5.33 = 5.3 D" offset 0,-0.6
  set xrange [-1.5:12]
  set yrange [0:1]
  set object 1 rect from -1.5,0 to 0,1 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 5.33151,0 to 5.33151,1 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig4.dat' index 2 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "job 13, D = 8: s = 40, L = 32.7 = 4.1 D" offset 0,-0.6
  set xrange [-1.5:96]
  set yrange [0:8]
  set object 1 rect from -1.5,0 to 0,8 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 96,0 to 96,8 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 32.6556,0 to 32.6556,8 nohead lw 3 lc rgb "#e00000" front
  set xlabel "x"
  plot 'fig4.dat' index 3 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset multiplot
  unset output
}
