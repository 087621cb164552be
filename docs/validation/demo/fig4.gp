# fig4.gp: Figure 4: side views at L = 4D (or the nearest frame) for each gap, sweep demo
# Written by grainpress report from sweep demo of grainpress-demo.db; the numbers are in fig4.dat.
# Redraw (after editing): gnuplot fig4.gp in this folder writes fig4.png and fig4.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 1200,536 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1200,536 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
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
  set multiplot layout 3,1 title "Figure 4: sweep demo, side views near L = 4D\n{/*0.85 x from the piston face (left) against z; grains coloured by diameter, darker smaller; red line: L}" margins 0.06,0.98,0.1026,0.8694 spacing 0,0.1157
  unset object
  unset arrow
  set title "job 1, D = 2: s = 9, L = 9.38 = 4.7 D" offset 0,-0.6
  set xrange [-1.5:24]
  set yrange [0:2]
  set object 1 rect from -1.5,0 to 0,2 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 9.37931,0 to 9.37931,2 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig4.dat' index 0 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "job 2, D = 3: s = 13, L = 12.3 = 4.1 D" offset 0,-0.6
  set xrange [-1.5:30.5]
  set yrange [0:3]
  set object 1 rect from -1.5,0 to 0,3 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 30,0 to 30.5,3 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 12.322,0 to 12.322,3 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig4.dat' index 1 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "job 3, D = 4: s = 17, L = 15 = 3.7 D" offset 0,-0.6
  set xrange [-1.5:39.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 39,0 to 39.5,4 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 14.9755,0 to 14.9755,4 nohead lw 3 lc rgb "#e00000" front
  set xlabel "x"
  plot 'fig4.dat' index 2 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset multiplot
  unset output
}
