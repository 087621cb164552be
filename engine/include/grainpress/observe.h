/* grainpress/observe.h: from a running simulation to the paper's numbers.
 * 1-D coarse graining along x (piston frame), the front fit of each
 * sample, and the run summary (docs/physics.md "Coarse graining", "Observables").
 * Pure computation: no files, no database. */
#ifndef GRAINPRESS_OBSERVE_H
#define GRAINPRESS_OBSERVE_H

#include <stddef.h>
#include <stdint.h>

#include "grainpress/error.h"
#include "grainpress/params.h"
#include "grainpress/sim.h"

/* Fields of a profile, in storage order. */
typedef enum gp_field {
  GP_F_NU = 0,  /* solid fraction */
  GP_F_RHO,     /* mass density */
  GP_F_VX, GP_F_VY, GP_F_VZ, /* mean velocity (lab frame) */
  GP_F_SXX, GP_F_SYY, GP_F_SZZ, GP_F_SXY, GP_F_SXZ, GP_F_SYZ, /* stress, compression > 0 */
  GP_F_Z,       /* coordination number */
  GP_F_KY, GP_F_KZ, GP_F_MU, GP_F_ALPHA, /* derived per bin (NaN where undefined) */
  GP_NFIELDS
} gp_field;

/* Column name of a field ("nu", "rho", "vx", ..., "sxx", ..., "Z", "Ky", "Kz", "mu", "alpha"). */
const char *gp_field_name(gp_field f);

/* Fields on bins centred at x_k = (k + 1/2) dx, k < nbins, x from the piston face. */
typedef struct gp_profile {
  size_t nbins;
  double dx;
  double *v; /* nbins * GP_NFIELDS values, v[k * GP_NFIELDS + f] */
} gp_profile;

void gp_profile_init(gp_profile *pr, size_t nbins, double dx);
void gp_profile_free(gp_profile *pr);
static inline double gp_profile_at(const gp_profile *pr, size_t k, gp_field f) {
  return pr->v[k * GP_NFIELDS + (size_t)f];
}

/* Coarse grain the current state of s: particles and the contacts recorded by
 * the last force evaluation (gp_sim_record_contacts must have been on).
 * Gaussian kernel of std cg_width cut at 3 widths and renormalised, fields
 * divided by W D.  The profile spans the piston face to the far wall. */
gp_rc gp_cg_compute(const gp_sim *s, gp_profile *out, gp_error *err);

/* The same coarse graining on plain arrays (unit tests, tools): no sim needed.
 * Positions are in the lab frame; the profile starts at x0 (the piston face)
 * and spans length.  Contacts follow the gp_contact convention of sim.h
 * (indices into these arrays, f on grain i, branch = x_i - x_j for pairs and
 * x_i - c for walls).  Masses and radii are taken as given (V = 4/3 pi r^3). */
typedef struct gp_cg_input {
  size_t n;
  const double (*x)[3];
  const double (*v)[3];
  const double *r;
  const double *m;
  const gp_contact *contacts; /* may be NULL when ncontacts == 0 */
  size_t ncontacts;
  double W, D;   /* cross-section W D divides every field */
  double x0;     /* lab x of the profile origin (piston face) */
  double length; /* profile extent from x0 (far wall at x0 + length) */
  double width;  /* kernel standard deviation (cg_width) */
  double dx;     /* bin spacing (cg_dx) */
  double g;      /* gravity now, for the weight term of K_z */
} gp_cg_input;

/* Coarse grain in into out.  out must be zeroed or hold a profile from
 * gp_profile_init; its storage is resized to floor(length / dx) bins (at
 * least 1).  Returns GP_ERR_INVALID (naming the value) for a non-positive
 * W, D, width, dx or length, or a contact index out of range. */
gp_rc gp_cg_compute_arrays(const gp_cg_input *in, gp_profile *out, gp_error *err);

/* The front fit of one sample (docs/physics.md "Front"). */
typedef struct gp_front {
  int ok;          /* 1 when the fit had >= 3 points, a positive slope, a
                      plug exists (L_direct > 0) and L >= 0; L and
                      L_undisturbed are NaN otherwise */
  int npoints;     /* points with phi0 + 0.1 <= phi <= 0.9 */
  double b, tan_theta, theta_deg;
  double L;        /* (b - D) / tan(theta) */
  double L_undisturbed; /* (b - phi0 D) / tan(theta) */
  double resid;    /* rms residual of phi D about the line */
  double L_direct; /* where phi last falls below 0.9, from the piston */
  double L_top;    /* where contact with the top plate ends (NaN if none) */
} gp_front;

/* Fit the front of profile pr with the given nu_m and phi0 (D from p).
 * top_contact_x: x (piston frame) of the farthest grain touching the top
 * plate, or NaN. */
void gp_front_fit(const gp_profile *pr, const gp_params *p, double nu_m, double phi0,
                  double top_contact_x, gp_front *out);

/* One sample: scalars measured at the sample step, front filled later. */
typedef struct gp_sample {
  int64_t step;
  double t, s;
  double sigma_p;      /* piston normal stress, mean over the steps since the previous sample */
  double sigma_p_now;  /* the same at the sample step alone */
  double max_overlap;  /* largest overlap / smaller diameter */
  double ekin;
  double n_contacts;
  double top_contact_x;/* farthest grain touching the top plate, piston frame (NaN if none) */
  /* health = warn: since the previous sample, the largest overlap of any step
   * and the most grains outside the cell at one step (0 under abort) */
  double overlap_peak;
  double n_outside;
  /* Mobilised wall friction (gp_mobilised_friction): sum |F_t| / sum |F_n|
   * over the grain-plate contacts of the plug zone, the grains with
   * 0 < x - x_p <= top_contact_x (where the bed spans the gap), and over
   * the grain-piston contacts.  NaN where no contact counts. */
  double mu_mob_plates, mu_mob_piston;
  gp_front front;      /* from gp_observer_analyse / gp_observer_provisional */
} gp_sample;

/* The run summary (docs/physics.md "Observables").  n_* say how many samples
 * each value rests on; NaN where a value could not be computed. */
typedef struct gp_summary {
  double nu_m; int nu_m_fallback; /* 1 when the plug never spanned 5D..10D */
  int n_nu_m;        /* samples nu_m is averaged over (1 for the fallback) */
  double phi0;       /* measured */
  int n_phi0;        /* 1 (the t = 0 sample), 0 when there is none */
  double theta_deg, theta_std; int n_theta;
  /* Growth of the plug: slope of the direct plug length L_direct(s) over
   * the window samples, its standard error and rms residual; the slope of
   * the straight-line front's L over the same samples beside it. */
  double Ls_slope, Ls_slope_err, Ls_resid, Ls_predicted; int n_Ls;
  double Ls_fit_slope, Ls_fit_slope_err; int n_Ls_fit;
  double Ky, Ky_std, Kz, Kz_std; int n_K;
  /* K_z fitted to sigma_n^p(L): with the predicted sigma_T in the model and
   * relative residuals (the paper's recipe); with the measured sigma_T;
   * with the predicted sigma_T and absolute residuals. */
  double Kz_fit, Kz_fit_err; int n_fit;
  double Kz_fit_meas, Kz_fit_meas_err;
  double Kz_fit_abs, Kz_fit_abs_err;
  double sigmaT, sigmaT_std, sigmaT_pred; int n_sigmaT;
  /* The paper's recipe on the straight-line front's L instead of L_direct:
   * sigma_xx at x = L over the window samples with a fitted front, and the
   * K_z fit (predicted sigma_T) on mid-interval fitted L. */
  double sigmaT_Lfit, sigmaT_Lfit_std; int n_sigmaT_Lfit;
  double Kz_fit_Lfit, Kz_fit_Lfit_err;
  double alpha, Z; int n_plug;
  /* The samples' mobilised wall friction averaged over the window samples
   * (2D <= L_direct <= 10D) that have it, with the standard deviation;
   * n_mob samples for the plates, n_mob_piston for the piston. */
  double mu_mob_plates, mu_mob_plates_std; int n_mob;
  double mu_mob_piston, mu_mob_piston_std; int n_mob_piston;
  double max_overlap;
  /* health = warn: the largest overlap_peak and n_outside of the samples
   * (0 under abort; a run with either above its limit is flagged) */
  double overlap_peak, n_outside_max;
  double L_direct_max; /* the longest direct plug length of the run */
  int n_samples;
  char note[512];    /* why each value that is NaN is NaN ("" when none): the
                        runner stores it and logs it as an event */
} gp_summary;

/* Collects the samples and profiles of one run. */
typedef struct gp_observer gp_observer;

gp_observer *gp_observer_create(const gp_params *p);
void gp_observer_destroy(gp_observer *o);

/* Take a sample of s now (contacts must have been recorded in its last
 * force evaluation).  Resets the sim's piston-force running sum. */
gp_rc gp_observer_sample(gp_observer *o, gp_sim *s, gp_error *err);

size_t gp_observer_count(const gp_observer *o);
const gp_sample *gp_observer_get(const gp_observer *o, size_t i);
const gp_profile *gp_observer_profile(const gp_observer *o, size_t i);

/* A provisional front of the latest sample, from a nu_m estimated on the
 * data so far (progress lines and the stop criterion). */
void gp_observer_provisional(const gp_observer *o, gp_front *out);

/* Final analysis: nu_m and phi0 from all samples, the front of every sample
 * refitted with them, then the summary. */
gp_rc gp_observer_analyse(gp_observer *o, gp_summary *out, gp_error *err);

/* For the checkpoint: append a sample with its profile (copied) as read back. */
gp_rc gp_observer_restore(gp_observer *o, const gp_sample *smp, const gp_profile *pr,
                          gp_error *err);

/* Building blocks, exposed for tests. */
/* Mean of field f over x in [a, b] (trapezoid over the bins inside). */
double gp_profile_mean(const gp_profile *pr, gp_field f, double a, double b);
/* Fit K_z of the piston-stress model to (L, sigma) pairs with L/D >= 2. */
gp_rc gp_fit_kz(const double *L, const double *sigma, size_t n, const gp_params *p,
                double nu_m, double phi0, double tan_theta, double *kz, double *kz_err,
                gp_error *err);
/* The general fit: the model with threshold stress sigma_T (predicted or
 * measured) at the front, sigma(L) = sigma_T e^(a L) + (D rho_p nu_m g /
 * (2 K_z)) (e^(a L) - 1), a = 2 mu_w K_z / D (mu_w the plates' friction,
 * gp_params_mu_t_wall); with the predicted sigma_T it is
 * gp_model_sigma_p.  absolute = 0: residuals relative to each sigma (the
 * paper's semilog view, every sample alike); 1: absolute residuals (the
 * largest stresses dominate).  Pairs with L/D >= 2 and sigma > 0 only. */
gp_rc gp_fit_kz_general(const double *L, const double *sigma, size_t n, const gp_params *p,
                        double nu_m, double sigma_T, int absolute, double *kz,
                        double *kz_err, gp_error *err);
/* The model with a given threshold stress sigma_T (see gp_fit_kz_general). */
double gp_model_sigma_p_T(const gp_params *p, double nu_m, double sigma_T, double kz, double L);
/* sigma_T predicted by the wedge's limit equilibrium with the plates'
 * friction mu_w at its base and mu_t on its failure plane:
 * D rho_p nu_m g (mu_w + mu phi0^2 cos^2 theta) / (2 tan theta)
 * (docs/physics.md "The model with a wall friction"; the paper's at mu_w = mu). */
double gp_sigma_t_pred(const gp_params *p, double nu_m, double phi0, double tan_theta);
/* The model sigma_xx(x = 0) at plug length L with the plates' friction mu_w:
 * (D rho_p nu_m g / (2 K_z)) ((K_z (mu_w + mu phi0^2 cos^2 theta) / tan theta
 * + 1) e^(2 mu_w K_z L / D) - 1). */
double gp_model_sigma_p(const gp_params *p, double nu_m, double phi0, double tan_theta,
                        double kz, double L);
/* The summary of n samples whose fronts were fitted with nu_m and phi0
 * (the second half of gp_observer_analyse; pr[i] is sample i's profile).
 * The plug length L of every window is the direct one, front.L_direct
 * (docs/physics.md "Plug length"): windows (docs/physics.md "Summary windows") over
 * samples with 2D <= L <= 10D, theta of those with a fitted front; K,
 * alpha, Z of each averaged over L/4 <= x <= 3L/4; sigma_T measured as
 * sigma_xx at x = L.  The K_z fits pair each sample's sigma_p (the mean
 * over the interval since the previous sample) with L at the middle of that
 * interval, the mean of the two samples' L (gp_summary_fit_pairs).  Fills
 * every field of out except the nu_m and phi0 bookkeeping, which it copies
 * from the arguments. */
void gp_summary_compute(const gp_sample *smp, const gp_profile *pr, size_t n,
                        const gp_params *p, double nu_m, int nu_m_fallback, int n_nu_m,
                        double phi0, int n_phi0, gp_summary *out);
/* The (L, sigma_p) pairs of the K_z fits: for each sample i >= 1 with
 * finite sigma_p and finite plug lengths at i - 1 and i, L = (L_direct[i-1]
 * + L_direct[i]) / 2 (the plug length at the middle of the interval sigma_p
 * is averaged over; L grows linearly over one interval) and sigma =
 * sigma_p[i].  L and sigma need room for n values; returns the count. */
size_t gp_summary_fit_pairs(const gp_sample *smp, size_t n, double *L, double *sigma);
/* The mobilised friction of the walls at one step, from its recorded
 * contacts ct[0..nc-1] (gp_sim_contacts: f the force on grain i) and the
 * grains' positions x[0..n-1], piston face at xp: *plates = sum |F_t| /
 * sum |F_n| over the contacts with the plates (z = 0, z = D) of grains
 * with 0 < x - xp <= L, F_t the force's part in the plate's plane (x, y)
 * and F_n its normal (z) part; *piston = the same over the contacts with
 * the piston, F_t in its plane (y, z), F_n along x.  Summed in record
 * order.  NaN where no contact counts or the sum of |F_n| is 0 (*plates
 * also when L is NaN). */
void gp_mobilised_friction(const gp_contact *ct, size_t nc, const double (*x)[3], size_t n,
                           double xp, double L, double *plates, double *piston);
/* |x-component| of the major principal stress eigenvector of a symmetric
 * tensor (xx, yy, zz, xy, xz, yz). */
double gp_alpha_of(const double s6[6]);

#endif
