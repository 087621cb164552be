-- grainpress database schema, version 7: the health policy and the wall spin lock.
-- health = 'abort' fails a run whose grain leaves the cell or whose
-- overlap passes overlap_max; 'warn' keeps it running and records, per
-- sample, the largest overlap and the most grains outside the cell since
-- the sample before (docs/physics.md "Health").  wall_spin = 'locked'
-- holds the spin of a grain touching a wall at zero ("Walls").  Existing
-- jobs are abort and free; their hashes do not change (the canonical form
-- names a choice parameter only when it is not its default).

ALTER TABLE jobs ADD COLUMN health TEXT NOT NULL DEFAULT 'abort';
ALTER TABLE jobs ADD COLUMN wall_spin TEXT NOT NULL DEFAULT 'free';
ALTER TABLE sample_data ADD COLUMN overlap_peak REAL NOT NULL DEFAULT 0;
ALTER TABLE sample_data ADD COLUMN n_outside REAL NOT NULL DEFAULT 0;
ALTER TABLE summaries ADD COLUMN overlap_peak REAL;
ALTER TABLE summaries ADD COLUMN n_outside_max REAL;

-- The views name the new columns last, so that existing positions stay.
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
       s.mu_mob_piston, s.mu_mob_piston_std, s.n_mob_piston,
       j.health, j.wall_spin, s.overlap_peak, s.n_outside_max
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';

DROP VIEW samples;

CREATE VIEW samples AS
SELECT job_id, step, t, s, L, theta_deg, sigma_p, max_overlap, n_contacts,
       idx, b, tan_theta, npoints, resid, L_direct, L_top, L_undisturbed,
       sigma_p_now, ekin, final,
       mu_mob_plates, mu_mob_piston, overlap_peak, n_outside
FROM sample_data;
