# fig1.gp: Figure 1: job 2 (D = 5, φ_0 = 0.5, I = 0.01), side views (x-z) at 6 piston displacements
# Written by grainpress report from job 2 of final.db; the numbers are in fig1.dat.
# Redraw (after editing): gnuplot fig1.gp in this folder writes fig1.png and fig1.svg (the SVG only with "png svg" below: too many grains for a small one).
do for [out in "png"] {
  if (out eq "png") {
    set terminal pngcairo size 1200,877 enhanced font "DejaVu Sans,11" linewidth 1.4
  } else {
    set terminal svg size 1200,877 enhanced font "DejaVu Sans,11" linewidth 1.4 background "white"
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
  set multiplot layout 6,1 title "Figure 1: job 2 (D = 5, φ_0 = 0.5, I = 0.01), side views\n{/*0.85 x from the piston face (left) against z; grains coloured by diameter, darker smaller; red line: L}" margins 0.06,0.98,0.0627,0.9202 spacing 0,0.0707
  unset object
  unset arrow
  set title "s = 5" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 80,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set xlabel ""
  plot 'fig1.dat' index 0 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 10, L = 5.75" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 75,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 5.74744,0 to 5.74744,5 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 1 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 15, L = 8.7" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 70,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 8.70122,0 to 8.70122,5 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 2 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 20, L = 14.3" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 65,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 14.3329,0 to 14.3329,5 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 3 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 25, L = 21" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 60,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 20.967,0 to 20.967,5 nohead lw 3 lc rgb "#e00000" front
  set xlabel ""
  plot 'fig1.dat' index 4 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset object
  unset arrow
  set title "s = 30, L = 23.8" offset 0,-0.6
  set xrange [-1.5:80.5]
  set yrange [0:5]
  set object 1 rect from -1.5,0 to 0,5 fc rgb "#777777" fs solid 1 behind
  set object 2 rect from 55,0 to 80.5,5 fc rgb "#777777" fs solid 1 behind
  set arrow 1 from 23.8012,0 to 23.8012,5 nohead lw 3 lc rgb "#e00000" front
  set xlabel "x"
  plot 'fig1.dat' index 5 using 1:2:($3/2):3 with circles lc palette fs solid 1.0 noborder
  unset multiplot
  unset output
}
