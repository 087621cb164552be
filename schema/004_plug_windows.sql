-- grainpress database schema, version 4: the summary on the direct plug
-- length.  The summary windows, the L(s) slope and the K_z fits
-- rest on L_direct (docs/physics.md "Plug length"); the straight-line
-- front's L stays in sample_data (NULL before a plug exists).  New summary
-- columns: the slope of the fitted L beside the direct one, the L(s) fit's
-- residual, the K_z fit with the measured sigma_T (the paper's recipe for
-- I >= 0.1) and with absolute residuals, the paper's recipe on the
-- straight-line front's L beside (sigma_T at x = L and the K_z fit), the
-- longest plug, and the note
-- that says why a value is NULL.  Running jobs report their direct plug
-- length beside L.  `grainpress summarize` recomputes older summaries.

ALTER TABLE summaries ADD COLUMN Ls_resid REAL;
ALTER TABLE summaries ADD COLUMN Ls_fit_slope REAL;
ALTER TABLE summaries ADD COLUMN Ls_fit_slope_err REAL;
ALTER TABLE summaries ADD COLUMN n_Ls_fit INTEGER;
ALTER TABLE summaries ADD COLUMN Kz_fit_meas REAL;
ALTER TABLE summaries ADD COLUMN Kz_fit_meas_err REAL;
ALTER TABLE summaries ADD COLUMN Kz_fit_abs REAL;
ALTER TABLE summaries ADD COLUMN Kz_fit_abs_err REAL;
ALTER TABLE summaries ADD COLUMN L_direct_max REAL;
ALTER TABLE summaries ADD COLUMN note TEXT;
ALTER TABLE summaries ADD COLUMN sigmaT_Lfit REAL;
ALTER TABLE summaries ADD COLUMN sigmaT_Lfit_std REAL;
ALTER TABLE summaries ADD COLUMN n_sigmaT_Lfit INTEGER;
ALTER TABLE summaries ADD COLUMN Kz_fit_Lfit REAL;
ALTER TABLE summaries ADD COLUMN Kz_fit_Lfit_err REAL;
ALTER TABLE jobs ADD COLUMN progress_L_direct REAL;

DROP VIEW fig5_gap;
DROP VIEW fig6_phi0;
DROP VIEW fig7_inertial;
DROP VIEW summary;

-- One row per finished job.
CREATE VIEW summary AS
SELECT j.id AS job_id, j.sweep, j.D, j.W, j.phi0, j.I, j.seed, j.dt,
       s.nu_m, s.phi0_measured, s.theta_deg, s.theta_std,
       s.Ls_slope, s.Ls_slope_err, s.Ls_predicted,
       s.Kz_fit, s.Kz_fit_err, s.Kz, s.Kz_std, s.Ky, s.Ky_std,
       s.sigmaT, s.sigmaT_std, s.sigmaT_pred, s.alpha, s.Z, s.max_overlap,
       s.n_samples, s.nu_m_fallback, s.n_theta, s.n_K, s.n_fit, s.n_sigmaT,
       s.Kz_fit_meas, s.Kz_fit_meas_err, s.Kz_fit_abs, s.Kz_fit_abs_err,
       s.Ls_resid, s.n_Ls, s.Ls_fit_slope, s.Ls_fit_slope_err, s.L_direct_max, s.note,
       s.sigmaT_Lfit, s.sigmaT_Lfit_std, s.n_sigmaT_Lfit, s.Kz_fit_Lfit, s.Kz_fit_Lfit_err
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';

-- The paper's figures, one row per job (filter by sweep).
-- Figure 5: against gap spacing D.
CREATE VIEW fig5_gap AS
SELECT job_id, sweep, D, phi0_measured, nu_m, theta_deg, theta_std,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred, alpha
FROM summary ORDER BY sweep, D;
-- Figure 6: against the initial packing fraction.
CREATE VIEW fig6_phi0 AS
SELECT job_id, sweep, phi0, phi0_measured, D, nu_m, theta_deg, theta_std,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred
FROM summary ORDER BY sweep, phi0_measured;
-- Figure 7: against the inertial number (L/s slope: wall slip).  Both K_z
-- fits: with the predicted sigma_T (Kz_fit) and with the measured one
-- (Kz_fit_meas, the paper's recipe for I >= 0.1).
CREATE VIEW fig7_inertial AS
SELECT job_id, sweep, I, D, phi0_measured, nu_m, theta_deg, theta_std,
       Ls_slope, Ls_slope_err, Ls_predicted,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Kz_fit_meas, Kz_fit_meas_err,
       Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred
FROM summary ORDER BY sweep, I;
