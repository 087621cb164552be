-- grainpress database schema, version 2: progress columns for running jobs
-- and the views users and scripts query (docs/cli.md lists them).

ALTER TABLE jobs ADD COLUMN progress_step INTEGER;
ALTER TABLE jobs ADD COLUMN progress_s REAL;
ALTER TABLE jobs ADD COLUMN progress_L REAL;
ALTER TABLE jobs ADD COLUMN progress_sigma_p REAL;
ALTER TABLE jobs ADD COLUMN progress_rate REAL;   -- particle-steps per second

-- One row per finished job.
CREATE VIEW summary AS
SELECT j.id AS job_id, j.sweep, j.D, j.W, j.phi0, j.I, j.seed, j.dt,
       s.nu_m, s.phi0_measured, s.theta_deg, s.theta_std,
       s.Ls_slope, s.Ls_slope_err, s.Ls_predicted,
       s.Kz_fit, s.Kz_fit_err, s.Kz, s.Kz_std, s.Ky, s.Ky_std,
       s.sigmaT, s.sigmaT_std, s.sigmaT_pred, s.alpha, s.Z, s.max_overlap,
       s.n_samples, s.nu_m_fallback, s.n_theta, s.n_K, s.n_fit, s.n_sigmaT
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';

-- One row per sample (front columns final once the job is done).
CREATE VIEW samples AS
SELECT job_id, step, t, s, L, theta_deg, sigma_p, max_overlap, n_contacts,
       idx, b, tan_theta, npoints, resid, L_direct, L_top, L_undisturbed,
       sigma_p_now, ekin, final
FROM sample_data;

-- One row per sample and bin; phi = nu / nu_m needs the job's summary.
CREATE VIEW profiles AS
SELECT p.job_id, p.step, p.x, p.nu, p.nu / m.nu_m AS phi,
       p.sxx, p.syy, p.szz, p.sxz, p.Z, p.Ky, p.Kz, p.mu, p.alpha,
       p.k, p.rho, p.vx, p.vy, p.vz, p.sxy, p.syz
FROM profile_data p LEFT JOIN summaries m ON m.job_id = p.job_id;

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
-- Figure 7: against the inertial number (L/s slope: wall slip).
CREATE VIEW fig7_inertial AS
SELECT job_id, sweep, I, D, phi0_measured, nu_m, theta_deg, theta_std,
       Ls_slope, Ls_slope_err, Ls_predicted,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred
FROM summary ORDER BY sweep, I;
