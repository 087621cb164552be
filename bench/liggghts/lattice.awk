# lattice.awk: a LAMMPS/LIGGGHTS "atom_style granular" data file of the
# benchmark cell (x in [0, X], y periodic in [0, W), z in [0, D]) filled with
# hexagonal close packed layers of spacing 1 and diameters uniform in
# [dmin, 1].  Only a fallback for bench/compare.sh when grainpress cannot
# write its own settled state (grainpress bench --write-lammps); the fill is
# not the engine's fill.  Usage: awk -v X=60 -v W=10 -v D=5 -f lattice.awk
BEGIN {
  if (X == "") X = 60; if (W == "") W = 10; if (D == "") D = 5;
  if (dmin == "") dmin = 0.5; if (seed == "") seed = 1;
  srand(seed);
  pi = atan2(0, -1); rho = 6 / pi;
  dy = sqrt(3) / 2; dz = sqrt(2 / 3);
  ny = int(W / dy); if (ny % 2) ny--;      # even: rows alternate across the period
  dyw = W / ny;                            # rows stretched to fit the period
  nx = int(X - 1) + 1;
  n = 0;
  for (k = 0; 0.5 + k * dz <= D - 0.5 + 1e-9; k++)
    for (j = 0; j < ny; j++)
      for (i = 0; i < nx; i++) {
        x = 0.5 + i + 0.5 * (j % 2) + 0.5 * (k % 2);
        y = j * dyw + (k % 2) * dyw / 3;
        z = 0.5 + k * dz;
        if (x > X - 0.5 + 1e-9) continue;
        n++; px[n] = x; py[n] = y; pz[n] = z; pd[n] = dmin + (1 - dmin) * rand();
      }
  printf "grainpress benchmark cell (lattice.awk fallback fill)\n\n";
  printf "%d atoms\n2 atom types\n\n", n;
  printf "0 %g xlo xhi\n0 %g ylo yhi\n0 %g zlo zhi\n\nAtoms\n\n", X, W, D;
  for (a = 1; a <= n; a++)
    printf "%d 1 %.6f %.9f %.9f %.9f %.9f\n", a, pd[a], rho, px[a], py[a], pz[a];
}
