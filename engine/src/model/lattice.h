/* model/lattice.h: the pure lattice functions of the fill (lattice.c): sites
 * of the hexagonal close-packed lattice of spacing a in an X by W by D cell
 * (periodic in y), in one of two orientations, and the derived quantities
 * that params.c checks a job against and sim.c sets up the growth phase
 * with.  Not installed, not for the runner. */
#ifndef GP_MODEL_LATTICE_H
#define GP_MODEL_LATTICE_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/params.h"

/* Sites of spacing a in orientation upright (0: close-packed layers parallel
 * to the plates; 1: close-packed planes upright, parallel to x-z); returns
 * the count, and writes the positions to out[0..count-1] when out != NULL. */
size_t gp_lattice_sites(double X, double W, double D, double a, int upright,
                        double (*out)[3]);
/* 1 when the upright orientation holds more sites than the flat one. */
int gp_lattice_upright(double X, double W, double D, double a);

/* Sites of the hexagonal fill lattice of spacing a in an X by W by D cell,
 * the better orientation. */
size_t gp_fill_capacity(double X, double W, double D, double a);
/* The fill's lattice spacing for resolved params q: 1 when that lattice holds
 * the requested volume with 5% to spare, else the largest spacing down to
 * GP_FILL_A_MIN that does. */
double gp_fill_spacing(const gp_params *q);
#define GP_FILL_A_MIN 0.75
/* Volume margin of gp_fill_spacing: the lattice must hold 5% more than asked. */
#define GP_FILL_MARGIN 1.05
/* Fastest growth of the radius cap (per unit time): the over-damped contacts
 * then overlap by about gamma_n rate / k_n = 1e-3 while grains make room. */
#define GP_GROW_RATE 0.1
/* Steps of the growth phase for resolved params q and spacing a: 30% of the
 * settling, or longer when that would grow faster than GP_GROW_RATE; 0 when
 * a = 1 (no growth). */
int64_t gp_fill_grow_steps(const gp_params *q, double a);
/* Expected grain volume for diameters uniform in [d_min, 1]. */
double gp_fill_mean_volume(double d_min);

#endif
