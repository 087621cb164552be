-- inertial_dt.sql: the campaign's integrator in the inertial regime.  The
-- I sweep (sweep pw-inertial) runs implicit_damping at its default dt on two
-- fills (seeds 1 and 2) at each I; at I = 1 and 3 the first fill is also run
-- explicit at dt/2, where the time-step test found the explicit results
-- converged.  Per I and quantity, the same fill integrated both ways against
-- two fills integrated the same way:
--   implicit   the implicit_damping job of seed 1;
--   explicit   the explicit job of the same fill (D, W, phi0, I, seed);
--   diff       explicit - implicit;
--   fills      implicit seed 2 - implicit seed 1 (the spread one fill more
--              makes; empty until both are done);
--   verdict    'within the fills' when |diff| <= |fills|, else 'beyond'.
-- The integrator holds at that I when every quantity is within the fills.
-- sigma_n^p is taken at the sample nearest s = 15, 25 and 35 (within 0.5).
--   sqlite3 -markdown DB < docs/validation/inertial_dt.sql
WITH ex AS (
  SELECT e.id AS ex_id, e.I, e.seed,
         (SELECT i.id FROM jobs i
          WHERE i.sweep = e.sweep AND i.integrator = 'implicit_damping' AND i.state = 'done'
            AND i.D = e.D AND i.W = e.W AND i.phi0 = e.phi0 AND i.I = e.I AND i.seed = e.seed)
           AS im_id,
         (SELECT o.id FROM jobs o
          WHERE o.sweep = e.sweep AND o.integrator = 'implicit_damping' AND o.state = 'done'
            AND o.D = e.D AND o.W = e.W AND o.phi0 = e.phi0 AND o.I = e.I AND o.seed != e.seed
          ORDER BY o.seed LIMIT 1) AS other_id
  FROM jobs e
  WHERE e.sweep = 'pw-inertial' AND e.integrator = 'explicit' AND e.state = 'done'
),
pts(s_at) AS (VALUES (15.0), (25.0), (35.0)),
near AS (
  SELECT d.job_id, pts.s_at, d.sigma_p,
         row_number() OVER (PARTITION BY d.job_id, pts.s_at ORDER BY abs(d.s - pts.s_at)) AS k
  FROM sample_data d CROSS JOIN pts
  WHERE abs(d.s - pts.s_at) <= 0.5
    AND d.job_id IN (SELECT ex_id FROM ex UNION SELECT im_id FROM ex UNION SELECT other_id FROM ex)
),
val AS (
  SELECT job_id AS id, 'Ky' AS name, 1 AS o, Ky AS v FROM summaries
  UNION ALL SELECT job_id, 'Kz', 2, Kz FROM summaries
  UNION ALL SELECT job_id, 'Kz_fit', 3, Kz_fit FROM summaries
  UNION ALL SELECT job_id, 'theta_deg', 4, theta_deg FROM summaries
  UNION ALL SELECT job_id, 'nu_m', 5, nu_m FROM summaries
  UNION ALL SELECT job_id, 'Ls_slope', 6, Ls_slope FROM summaries
  UNION ALL SELECT job_id, 'max_overlap', 7, max_overlap FROM summaries
  UNION ALL SELECT job_id, 'sigma_p(s=' || printf('%g', s_at) || ')', 7 + s_at / 10, sigma_p
            FROM near WHERE k = 1
),
row AS (
  SELECT ex.I, n.name, n.o, m.v AS im, x.v AS exv, x.v - m.v AS diff, f.v - m.v AS fills
  FROM ex
  JOIN (SELECT DISTINCT name, o FROM val) AS n
  LEFT JOIN val x ON x.id = ex.ex_id AND x.name = n.name
  LEFT JOIN val m ON m.id = ex.im_id AND m.name = n.name
  LEFT JOIN val f ON f.id = ex.other_id AND f.name = n.name
  WHERE ex.im_id IS NOT NULL AND x.v IS NOT NULL AND m.v IS NOT NULL
)
SELECT printf('%g', I) AS I, name AS quantity, printf('%.4g', im) AS implicit,
       printf('%.4g', exv) AS explicit, printf('%+.3g', diff) AS diff,
       CASE WHEN fills IS NULL THEN '' ELSE printf('%+.3g', fills) END AS fills,
       CASE WHEN fills IS NULL THEN ''
            WHEN abs(diff) <= abs(fills) THEN 'within the fills'
            ELSE 'beyond' END AS verdict
FROM row
ORDER BY I, o;
