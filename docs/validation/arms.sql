-- arms.sql: the same three fills integrated every way the paper-windows
-- campaign tries (jobs/paper-windows-dt.ini, and the wall-spin probe of
-- jobs/paper-windows.ini): the base case at W = 5 to a plug of 6 D, one
-- seed = one fill in every arm.  An arm is the integrator and dt, with
-- mu_r_wall and wall_spin where they are not the model's (1, free): the
-- time-step test and K_y test 2 (the wall's rotation constraint) in one
-- table.  Per quantity and arm: the mean over the arm's done jobs, the
-- standard error of that mean (std / sqrt(n)), and against the reference
-- arm (explicit at its largest dt, the walls as the model has them):
--   diff     = mean(arm) - mean(reference);
--   z        = diff / sqrt(se(arm)^2 + se(reference)^2), the two means' test;
--   z_paired = the mean of the per-seed differences over their standard
--              error, on the seeds done in both arms (the same fill
--              integrated two ways: the sharper test).
-- The reference's integrator is @ref_integrator where set (explicit when
-- not): docs/validation/arms_implicit.sql sets it to implicit_damping.
-- The rule (docs/validation.md "The time step is decided first"): an arm
-- whose |z| passes 2 for a quantity moves that quantity.
-- sigma_n^p is taken at the sample nearest s = 15, 25 and 35 (within 0.5;
-- every arm's plug reaches 6 D by s = 36).
--   sqlite3 -header -column DB < docs/validation/arms.sql
WITH job AS (
  SELECT id, seed,
         integrator || ' dt ' || printf('%.4g', dt)
           || CASE WHEN mu_r_wall != 1 THEN ' mu_r_wall ' || printf('%g', mu_r_wall) ELSE '' END
           || CASE WHEN wall_spin != 'free' THEN ' wall_spin ' || wall_spin ELSE '' END AS arm,
         dt, integrator, mu_r_wall = 1 AND wall_spin = 'free' AS model_walls
  FROM jobs
  WHERE sweep IN ('pw-dt', 'pw-murwall') AND state = 'done'
),
ref AS (
  SELECT arm FROM job WHERE integrator = coalesce(@ref_integrator, 'explicit') AND model_walls
  ORDER BY dt DESC LIMIT 1
),
pts(s_at) AS (VALUES (15.0), (25.0), (35.0)),
near AS (
  SELECT d.job_id, pts.s_at, d.sigma_p,
         row_number() OVER (PARTITION BY d.job_id, pts.s_at ORDER BY abs(d.s - pts.s_at)) AS k
  FROM sample_data d JOIN job ON job.id = d.job_id CROSS JOIN pts
  WHERE abs(d.s - pts.s_at) <= 0.5
),
sig AS (
  SELECT job_id AS id, s_at, sigma_p AS v FROM near WHERE k = 1
),
val AS (
  SELECT job.arm, job.seed, q.name, q.v
  FROM job JOIN (
    SELECT job_id, 'Ky' AS name, Ky AS v FROM summaries
    UNION ALL SELECT job_id, 'Kz', Kz FROM summaries
    UNION ALL SELECT job_id, 'Kz_fit', Kz_fit FROM summaries
    UNION ALL SELECT job_id, 'theta_deg', theta_deg FROM summaries
    UNION ALL SELECT job_id, 'nu_m', nu_m FROM summaries
    UNION ALL SELECT job_id, 'Ls_slope', Ls_slope FROM summaries
    UNION ALL SELECT job_id, 'max_overlap', max_overlap FROM summaries) AS q
    ON q.job_id = job.id
  UNION ALL
  SELECT job.arm, job.seed, 'sigma_p(s=' || printf('%g', sig.s_at) || ')', sig.v
  FROM job JOIN sig ON sig.id = job.id
),
arm AS (
  SELECT arm, name, count(v) AS n, avg(v) AS mean,
         CASE WHEN count(v) > 1
              THEN sqrt(max(sum(v * v) - sum(v) * sum(v) / count(v), 0) / (count(v) - 1))
                   / sqrt(count(v)) END AS se
  FROM val WHERE v IS NOT NULL GROUP BY arm, name
),
pair AS (
  SELECT a.arm, a.name, count(*) AS n, avg(a.v - r.v) AS d,
         CASE WHEN count(*) > 1
              THEN sqrt(max(sum((a.v - r.v) * (a.v - r.v))
                            - sum(a.v - r.v) * sum(a.v - r.v) / count(*), 0) / (count(*) - 1))
                   / sqrt(count(*)) END AS se
  FROM val a JOIN val r ON r.seed = a.seed AND r.name = a.name AND r.arm = (SELECT arm FROM ref)
  WHERE a.v IS NOT NULL AND r.v IS NOT NULL
  GROUP BY a.arm, a.name
)
SELECT arm.name AS quantity, arm.arm, arm.n,
       printf('%.4g', arm.mean) AS mean, printf('%.2g', arm.se) AS se,
       printf('%+.3g', arm.mean - r.mean) AS diff,
       CASE WHEN arm.arm = r.arm THEN '(reference)'
            WHEN arm.se IS NULL OR r.se IS NULL THEN ''
            WHEN arm.se = 0 AND r.se = 0 THEN ''
            ELSE printf('%+.2f', (arm.mean - r.mean) / sqrt(arm.se * arm.se + r.se * r.se))
       END AS z,
       CASE WHEN arm.arm = r.arm OR pair.se IS NULL THEN ''
            WHEN pair.se = 0 THEN CASE WHEN pair.d = 0 THEN 'equal' ELSE 'every seed by '
                                       || printf('%+.3g', pair.d) END
            ELSE printf('%+.2f (n %d)', pair.d / pair.se, pair.n) END AS z_paired
FROM arm
JOIN arm r ON r.name = arm.name AND r.arm = (SELECT arm FROM ref)
LEFT JOIN pair ON pair.arm = arm.arm AND pair.name = arm.name
ORDER BY arm.name, arm.arm = r.arm DESC, arm.arm;
