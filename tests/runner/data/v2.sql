-- A grainpress database at schema version 2 (schema/001_init.sql and
-- 002_views.sql) with one queued job, as written by grainpress before
-- migration 3 (snapshot_s); loaded by tests/runner/test_schema.c.
PRAGMA user_version = 2;
PRAGMA foreign_keys=OFF;
BEGIN TRANSACTION;
CREATE TABLE jobs (
  id            INTEGER PRIMARY KEY,
  hash          TEXT NOT NULL UNIQUE,      -- gp_params_hash of the resolved parameters
  canonical     TEXT NOT NULL,             -- gp_params_canonical (what the hash is of)
  state         TEXT NOT NULL DEFAULT 'queued'
                CHECK (state IN ('queued', 'running', 'done', 'failed', 'cancelled')),
  priority      INTEGER NOT NULL DEFAULT 0, -- higher runs first
  attempts      INTEGER NOT NULL DEFAULT 0, -- claims that did not end in a clean release
  max_attempts  INTEGER NOT NULL DEFAULT 5, -- given up (failed) after this many
  worker        TEXT,                       -- host:pid of the worker holding the lease
  lease_expires REAL,                       -- the lease is the worker's until then
  heartbeat_at  REAL,
  checkpoint    TEXT,                       -- path of the job's checkpoint file
  created_at    REAL NOT NULL,
  started_at    REAL,
  finished_at   REAL,
  last_error    TEXT,
  -- parameters, resolved (no zero-means-derived values), names as in job files
  D REAL NOT NULL, W REAL NOT NULL, X REAL NOT NULL, phi0 REAL NOT NULL, I REAL NOT NULL,
  d_min REAL NOT NULL, nu_ref REAL NOT NULL, seed INTEGER NOT NULL,
  dt REAL NOT NULL, t_settle REAL NOT NULL, L_stop REAL NOT NULL, s_max REAL NOT NULL,
  sample_ds REAL NOT NULL, cg_width REAL NOT NULL, cg_dx REAL NOT NULL,
  k_n REAL NOT NULL, gamma_n REAL NOT NULL,
  k_t REAL NOT NULL, gamma_t REAL NOT NULL, mu_t REAL NOT NULL,
  k_r REAL NOT NULL, gamma_r REAL NOT NULL, mu_r REAL NOT NULL, mu_r_wall REAL NOT NULL,
  skin REAL NOT NULL, overlap_max REAL NOT NULL,
  sweep TEXT NOT NULL DEFAULT ''
, progress_step INTEGER, progress_s REAL, progress_L REAL, progress_sigma_p REAL, progress_rate REAL);
INSERT INTO jobs VALUES(1,'02fa8b253d7f3cac','D=4;W=25;X=132;phi0=0.5;I=0.01;d_min=0.5;nu_ref=0.56999999999999995;seed=9;dt=9.9382692526634852e-05;t_settle=10;L_stop=40;s_max=72;sample_ds=0.5;cg_width=1;cg_dx=0.5;k_n=100000;gamma_n=1000;k_t=80000;gamma_t=0;mu_t=0.40000000000000002;k_r=80000;gamma_r=0;mu_r=0.001;mu_r_wall=1;skin=0.10000000000000001;overlap_max=0.050000000000000003','queued',0,0,5,NULL,NULL,NULL,NULL,1797151051.5584595202,NULL,NULL,NULL,4.0,25.0,132.0,0.5,0.010000000000000000208,0.5,0.56999999999999995115,9,9.9382692526634851953e-05,10.0,40.0,72.0,0.5,1.0,0.5,100000.0,1000.0,80000.0,0.0,0.4000000000000000222,80000.0,0.0,0.0010000000000000000208,1.0,0.10000000000000000555,0.050000000000000002775,'older',NULL,NULL,NULL,NULL,NULL);
CREATE TABLE sample_data (
  job_id        INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  step          INTEGER NOT NULL,
  idx           INTEGER NOT NULL,          -- sample index (0 at t = 0)
  t REAL, s REAL,
  sigma_p REAL, sigma_p_now REAL, max_overlap REAL, ekin REAL, n_contacts REAL,
  top_contact_x REAL,
  front_ok INTEGER, npoints INTEGER, b REAL, tan_theta REAL, theta_deg REAL,
  L REAL, L_undisturbed REAL, resid REAL, L_direct REAL, L_top REAL,
  final INTEGER NOT NULL DEFAULT 0,
  PRIMARY KEY (job_id, step)
) WITHOUT ROWID;
CREATE TABLE profile_data (
  job_id INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
  step   INTEGER NOT NULL,
  k      INTEGER NOT NULL,                 -- bin index; x = (k + 1/2) dx
  x      REAL NOT NULL,
  nu REAL, rho REAL, vx REAL, vy REAL, vz REAL,
  sxx REAL, syy REAL, szz REAL, sxy REAL, sxz REAL, syz REAL,
  Z REAL, Ky REAL, Kz REAL, mu REAL, alpha REAL,
  PRIMARY KEY (job_id, step, k)
) WITHOUT ROWID;
CREATE TABLE summaries (
  job_id INTEGER PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
  nu_m REAL, nu_m_fallback INTEGER,
  phi0_measured REAL,
  theta_deg REAL, theta_std REAL, n_theta INTEGER,
  Ls_slope REAL, Ls_slope_err REAL, Ls_predicted REAL, n_Ls INTEGER,
  Ky REAL, Ky_std REAL, Kz REAL, Kz_std REAL, n_K INTEGER,
  Kz_fit REAL, Kz_fit_err REAL, n_fit INTEGER,
  sigmaT REAL, sigmaT_std REAL, sigmaT_pred REAL, n_sigmaT INTEGER,
  alpha REAL, Z REAL, n_plug INTEGER,
  max_overlap REAL,
  n_samples INTEGER,
  engine_version TEXT
);
CREATE TABLE events (
  id     INTEGER PRIMARY KEY,
  job_id INTEGER NOT NULL,
  at     REAL NOT NULL,
  worker TEXT,
  event  TEXT NOT NULL,   -- enqueued claimed taken_over released finished failed gave_up lost cancelled retried
  detail TEXT
);
INSERT INTO events VALUES(1,1,1797151051.5585885047,NULL,'enqueued','D=4;W=25;X=132;phi0=0.5;I=0.01;d_min=0.5;nu_ref=0.56999999999999995;seed=9;dt=9.9382692526634852e-05;t_settle=10;L_stop=40;s_max=72;sample_ds=0.5;cg_width=1;cg_dx=0.5;k_n=100000;gamma_n=1000;k_t=80000;gamma_t=0;mu_t=0.40000000000000002;k_r=80000;gamma_r=0;mu_r=0.001;mu_r_wall=1;skin=0.10000000000000001;overlap_max=0.050000000000000003');
CREATE INDEX jobs_claim ON jobs (state, priority DESC, id);
CREATE INDEX jobs_sweep ON jobs (sweep);
CREATE INDEX events_job ON events (job_id, id);
CREATE VIEW summary AS
SELECT j.id AS job_id, j.sweep, j.D, j.W, j.phi0, j.I, j.seed, j.dt,
       s.nu_m, s.phi0_measured, s.theta_deg, s.theta_std,
       s.Ls_slope, s.Ls_slope_err, s.Ls_predicted,
       s.Kz_fit, s.Kz_fit_err, s.Kz, s.Kz_std, s.Ky, s.Ky_std,
       s.sigmaT, s.sigmaT_std, s.sigmaT_pred, s.alpha, s.Z, s.max_overlap,
       s.n_samples, s.nu_m_fallback, s.n_theta, s.n_K, s.n_fit, s.n_sigmaT
FROM jobs j JOIN summaries s ON s.job_id = j.id
WHERE j.state = 'done';
CREATE VIEW samples AS
SELECT job_id, step, t, s, L, theta_deg, sigma_p, max_overlap, n_contacts,
       idx, b, tan_theta, npoints, resid, L_direct, L_top, L_undisturbed,
       sigma_p_now, ekin, final
FROM sample_data;
CREATE VIEW profiles AS
SELECT p.job_id, p.step, p.x, p.nu, p.nu / m.nu_m AS phi,
       p.sxx, p.syy, p.szz, p.sxz, p.Z, p.Ky, p.Kz, p.mu, p.alpha,
       p.k, p.rho, p.vx, p.vy, p.vz, p.sxy, p.syz
FROM profile_data p LEFT JOIN summaries m ON m.job_id = p.job_id;
CREATE VIEW fig5_gap AS
SELECT job_id, sweep, D, phi0_measured, nu_m, theta_deg, theta_std,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred, alpha
FROM summary ORDER BY sweep, D;
CREATE VIEW fig6_phi0 AS
SELECT job_id, sweep, phi0, phi0_measured, D, nu_m, theta_deg, theta_std,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred
FROM summary ORDER BY sweep, phi0_measured;
CREATE VIEW fig7_inertial AS
SELECT job_id, sweep, I, D, phi0_measured, nu_m, theta_deg, theta_std,
       Ls_slope, Ls_slope_err, Ls_predicted,
       Kz, Kz_std, Kz_fit, Kz_fit_err, Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred
FROM summary ORDER BY sweep, I;
COMMIT;
