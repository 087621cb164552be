-- overlap_nu.sql: how much of a job's nu_m can be overlap.  nu sums the
-- grains' volumes as whole spheres, so a contact's lens is counted twice.
-- Two spheres of radius r overlapping by h = delta 2r share a lens of
-- (pi/12)(6r - h) h^2 <= 1.5 delta^2 of a sphere's volume; with Z contacts
-- a grain (Z/2 lenses a grain) nu reads high by about 0.75 Z delta^2, and
-- by at most
--   bound = 0.75 Z delta_max^2,
-- delta_max the job's largest overlap (a fraction of the smaller diameter:
-- the largest of the summary's max_overlap, taken at the samples, and of
-- overlap_peak, taken at every step under health = warn), every contact
-- taken at it.  Per done job of the paper-windows campaign's implicit
-- sweeps: nu_m, Z, delta_max, the bound as a fraction of nu_m, and nu_m
-- less it (the least nu_m the overlap allows).  A job without Z (no sample
-- with a plug of 2 D to 10 D) has no bound: Z, bound and nu_m less it are
-- empty.
--   sqlite3 -markdown DB < docs/validation/overlap_nu.sql
WITH o AS (
  SELECT j.id, j.sweep, j.D, j.I, j.seed, m.nu_m, m.Z,
         max(m.max_overlap, coalesce(m.overlap_peak, 0)) AS dmax
  FROM jobs j JOIN summaries m ON m.job_id = j.id
  WHERE j.state = 'done' AND j.integrator = 'implicit_damping' AND j.sweep LIKE 'pw-%'
)
SELECT id AS job, sweep, printf('%g', D) AS D, printf('%g', I) AS I, seed,
       printf('%.4f', nu_m) AS nu_m, iif(Z IS NULL, NULL, printf('%.2f', Z)) AS Z,
       printf('%.4f', dmax) AS delta_max,
       iif(Z IS NULL, NULL, printf('%.2e', 0.75 * Z * dmax * dmax)) AS bound,
       iif(Z IS NULL, NULL, printf('%.4f', nu_m * (1 - 0.75 * Z * dmax * dmax))) AS nu_m_less_bound
FROM o
ORDER BY sweep, D, I, seed, id;
