# fig1.gp: Figure 1: job 3 (D = 4, φ_0 = 0.5, I = 0.1), side views (x-z) at 6 piston displacements
# Written by grainpress report from job 3 of grainpress-demo.db; the numbers are in fig1.dat.
# Redraw (after editing): gnuplot fig1.gp in this folder writes fig1.png and fig1.svg.
do for [out in "png svg"] {
  if (out eq "png") {
    set terminal pngcairo size 1200,936 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1200,936 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
  }
  set output "fig1.".out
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
  set multiplot layout 6,1 title "Figure 1: job 3 (D = 4, φ_0 = 0.5, I = 0.1), side views\n{/*0.85 x from the piston face (left) against z; grains coloured by diameter, darker smaller; red line: L}" margins 0.06,0.98,0.0588,0.9252 spacing 0,0.0662
  unset object
  unset arrow
  set title "s = 1" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 55,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set xlabel ""
  plot 'fig1.dat' index 0 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 4" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 52,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set xlabel ""
  plot 'fig1.dat' index 1 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 7, L = 4.53" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 49,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 4.53443,0 to 4.53443,4 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 2 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 11, L = 6.76" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 44.9999,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 6.75512,0 to 6.75512,4 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 3 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 14, L = 11.2" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 42,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 11.1512,0 to 11.1512,4 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 4 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 17, L = 15" offset 0,-0.6
  set xrange [-1.5:55.5]
  set yrange [0:4]
  set object 1 rect from -1.5,0 to 0,4 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 39,0 to 55.5,4 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 14.9755,0 to 14.9755,4 nohead lw 3 lc rgb "#e00000" front
  set xlabel "x"
  plot 'fig1.dat' index 5 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset multiplot
  unset output
}
