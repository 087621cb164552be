-- A grainpress database at schema version 1 (schema/001_init.sql only) with
-- one queued job, as written by grainpress 0.1 before migration 2; loaded by
-- tests/runner/test_schema.c to test the migrations on open.
PRAGMA user_version = 1;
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
);
INSERT INTO jobs VALUES(1,'00000000deadbeef','D=5;...','queued',0,0,5,NULL,NULL,NULL,NULL,1700000000.0,NULL,NULL,NULL,5.0,20.0,120.0,0.5,0.010000000000000000208,0.5,0.56999999999999995115,7,9.0000000000000005672e-05,10.0,50.0,0.0,0.5,1.0,0.25,100000.0,1000.0,80000.0,0.0,0.4000000000000000222,80000.0,0.0,0.0010000000000000000208,1.0,0.29999999999999998889,0.050000000000000002775,'old');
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
INSERT INTO events VALUES(1,1,1700000000.0,NULL,'enqueued',NULL);
CREATE INDEX jobs_claim ON jobs (state, priority DESC, id);
CREATE INDEX jobs_sweep ON jobs (sweep);
CREATE INDEX events_job ON events (job_id, id);
COMMIT;
