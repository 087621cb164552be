-- grainpress database schema, version 5: the integrator parameter (issue
-- 11).  'explicit' is velocity Verlet as before; 'implicit_damping' solves
-- the normal dashpots backward in time (docs/physics.md "Implicit
-- damping").  Existing jobs are explicit; their hashes do not change (the
-- canonical form names the integrator only when it is not explicit).

ALTER TABLE jobs ADD COLUMN integrator TEXT NOT NULL DEFAULT 'explicit';

-- The summary view names the integrator (last, so that existing column
-- positions stay).  The figure views select from it by name.
DROP VIEW summary;

CREATE VIEW summary AS
SELECT j.id AS job_id, j.sweep, j.D, j.W, j.phi0, j.I, j.seed, j.dt,
       s.nu_m, s.phi0_measured, s.theta_deg, s.theta_std,
       s.Ls_slope, s.Ls_slope_err, s.Ls_predicted,
       s.Kz_fit, s.Kz_fit_err, s.Kz, s.Kz_std, s.Ky, s.Ky_std,
       s.sigmaT, s.sigmaT_std, s.sigmaT_pred, s.alpha, s.Z, s.max_overlap,
       s.n_samples, s.nu_m_fallback, s.n_theta, s.n_K, s.n_fit, s.n_sigmaT,
       s.Kz_fit_meas, s.Kz_fit_meas_err, s.Kz_fit_abs, s.Kz_fit_abs_err,
       s.Ls_resid, s.n_Ls, s.Ls_fit_slope, s.Ls_fit_slope_err, s.L_direct_max, s.note,
       s.sigmaT_Lfit, s.sigmaT_Lfit_std, s.n_sigmaT_Lfit, s.Kz_fit_Lfit, s.Kz_fit_Lfit_err,
       j.integrator
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';
