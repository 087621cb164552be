/* report/figs.h: what the report's files share inside report/: a job's
 * rows as loaded from the database (load.c), the side views (side.c) and
 * a job's report (fig_job.c), which a sweep's report draws for each job.
 * Not for the rest of the runner: report.h is the room's interface. */
#ifndef GP_REPORT_FIGS_H
#define GP_REPORT_FIGS_H

#include <stddef.h>
#include <stdint.h>

#include <sqlite3.h>

#include "grainpress/checkpoint.h"
#include "grainpress/error.h"
#include "queue/queue.h"
#include "report/page.h"


#define NSEL 5 /* Figure 3's five plug lengths */
#define NSIDE 6 /* Figure 1's six displacements */
/* Side views with more grains than this (all panels together) get no SVG:
 * gnuplot's SVG circles are polygons of ~1.7 kB, so the demo's (~7,800
 * grains drawn, 14 MB) still get one, a paper-size run's (~100,000) not. */
#define SIDE_SVG_MAX 10000

static const char *const SEL_COLOUR[NSEL] = {"#d000d0", "#e00000", "#00a000", "#0000e0",
                                             "#000000"};
#define FIT_COLOUR "#00b0d8"

/* ---- a job as the database holds it (load.c) ---- */

typedef struct rsmp {
  int64_t step;
  int idx, ok;     /* ok: a fitted front with a finite L */
  double s, L, Lu, b, tt, sigma_p, L_direct;
  double P;        /* the plug length the summary rests on: L_direct when
                      > 0, else NaN (docs/physics.md "Plug length") */
} rsmp;

typedef struct rsum {
  int has;
  double nu_m, phi0, theta_deg, Kz_fit, Kz_fit_err, Ls_slope, sigmaT, Kz_fit_meas,
      Kz_fit_meas_err;
} rsum;

typedef struct rjob {
  gp_job job;
  double progress_s;
  char snapfile[4096]; /* "" when the job has none */
  rsmp *smp;
  size_t ns;
  rsum sum;
  size_t nprof; /* profile rows */
  char label[256];  /* "job 1 (D = 2, phi0 = 0.5, I = 0.1)" */
  char state[160];  /* "" when done; else " [running: ...]" */
} rjob;

/* One profile of job id at step: x and the fields Figure 3 shows. */
enum { PX, PNU, PSXX, PSYY, PSZZ, PZ, PKY, PKZ, PMU, PALPHA, PNCOL };
typedef struct rprof {
  double (*v)[PNCOL];
  size_t n;
} rprof;

typedef struct rside {
  gp_snapshot_frame fr;
  double L;       /* plug length at the frame (nearest sample), NaN if none */
  double xmax;    /* right end of the view, piston frame */
  char title[200];
} rside;

void gp_rjob_free(rjob *j);
gp_rc gp_rdb_error(sqlite3 *d, gp_error *err, const char *what);
double gp_rcol_d(sqlite3_stmt *st, int c);
gp_rc gp_rjob_load(gp_queue *q, int64_t id, rjob *j, int *found, gp_error *err);
gp_rc gp_rprof_load(sqlite3 *d, int64_t id, int64_t step, rprof *pr, gp_error *err);
double gp_rjob_L_at(const rjob *j, double s);
void gp_side_views(gp_rep *r, gp_rfig *f, rside *v, size_t n, const double *D,
                       const char *title, const char *source);
void gp_side_size(size_t n, double xlen, double D, int *w, int *h);

#endif
