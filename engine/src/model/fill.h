/* model/fill.h: the initial packing of the cell (model/fill.c,
 * docs/physics.md "Fill"): grains on a perturbed lattice that the growth
 * phase of the run relaxes.  The lattice's geometry is model/lattice.h. */
#ifndef GP_MODEL_FILL_H
#define GP_MODEL_FILL_H

#include "grainpress/error.h"
#include "model/state.h"

/* Place the grains of s->p in the cell: allocates the grain arrays
 * (gp_sim_alloc_grains).  Returns GP_OK or an error in err. */
gp_rc gp_fill(gp_sim *s, gp_error *err);

#endif
