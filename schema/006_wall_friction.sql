-- grainpress database schema, version 6: the walls' own sliding friction
-- and how much of it the grains use.  mu_t_wall (grain-plate) and
-- mu_t_piston (grain-piston and grain-far wall) are NULL when the job does
-- not set them: the walls then have the grains' mu_t, and the job's hash is
-- the one it had before these columns existed (the canonical form names a
-- parameter of this kind only when it is set).  The summary view gives the value in
-- force, coalesce(mu_t_wall, mu_t).  The mobilised friction, sum |F_t| /
-- sum |F_n| over the grain-plate contacts of the plug zone and over the
-- grain-piston contacts, per sample and averaged over the summary window
-- (docs/physics.md "Mobilised wall friction"); NULL for samples written
-- before it existed.

ALTER TABLE jobs ADD COLUMN mu_t_wall REAL;
ALTER TABLE jobs ADD COLUMN mu_t_piston REAL;

ALTER TABLE sample_data ADD COLUMN mu_mob_plates REAL;
ALTER TABLE sample_data ADD COLUMN mu_mob_piston REAL;

ALTER TABLE summaries ADD COLUMN mu_mob_plates REAL;
ALTER TABLE summaries ADD COLUMN mu_mob_plates_std REAL;
ALTER TABLE summaries ADD COLUMN n_mob INTEGER;
ALTER TABLE summaries ADD COLUMN mu_mob_piston REAL;
ALTER TABLE summaries ADD COLUMN mu_mob_piston_std REAL;
ALTER TABLE summaries ADD COLUMN n_mob_piston INTEGER;

-- New columns last, so that existing column positions stay.  The figure
-- views select from summary by name.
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
       j.integrator,
       j.mu_t, coalesce(j.mu_t_wall, j.mu_t) AS mu_t_wall,
       coalesce(j.mu_t_piston, j.mu_t) AS mu_t_piston,
       s.mu_mob_plates, s.mu_mob_plates_std, s.n_mob,
       s.mu_mob_piston, s.mu_mob_piston_std, s.n_mob_piston
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';

DROP VIEW samples;

CREATE VIEW samples AS
SELECT job_id, step, t, s, L, theta_deg, sigma_p, max_overlap, n_contacts,
       idx, b, tan_theta, npoints, resid, L_direct, L_top, L_undisturbed,
       sigma_p_now, ekin, final,
       mu_mob_plates, mu_mob_piston
FROM sample_data;
