#!/bin/bash
# implicit.sh [IMPLICIT_DB [VALIDATION_DB]]: the time-step check of the
# implicit_damping integrator (docs/performance.md "Fewer steps"), every
# number from SQL.  The implicit runs (jobs/implicit.ini, docs/validation/
# implicit.db) against the explicit run at dt = 5e-5 with the same
# parameters and fill (job 3 of docs/validation/validation.db, [job val-dt]),
# and the explicit run at the default dt (job 1, another fill) for the
# scatter of two explicit runs.
#   sigma_p   geometric mean over s >= 2 of sigma_p(run) / sigma_p(job 3) at
#             the same piston displacement, the sd of the log ratio, and the
#             error of the mean (sd / sqrt(n))
#   L_direct  mean difference to job 3 over the same samples
#   K_y, K_z  per-sample mean over 0.25..0.75 L_direct, samples with
#             L_direct >= 4 and 9 <= s <= 16; mean and sd over the samples
set -u
here=$(cd "$(dirname "$0")" && pwd)
imp=${1:-$here/implicit.db}
val=${2:-$here/validation.db}
sqlite3 -header -column "$imp" "
ATTACH '$val' AS v;
WITH runs AS (
  SELECT 'implicit' AS db, id, integrator, dt FROM main.jobs
  UNION ALL SELECT 'validation', id, 'explicit', dt FROM v.jobs WHERE id IN (1, 3)),
pairs AS (
  SELECT 'implicit' AS db, a.job_id, a.sigma_p sa, b.sigma_p sb, a.L_direct la, b.L_direct lb
  FROM main.sample_data a JOIN v.sample_data b ON b.job_id = 3 AND abs(b.s - a.s) < 1e-3
  WHERE a.s >= 2 AND a.sigma_p > 0 AND b.sigma_p > 0
  UNION ALL
  SELECT 'validation', a.job_id, a.sigma_p, b.sigma_p, a.L_direct, b.L_direct
  FROM v.sample_data a JOIN v.sample_data b ON b.job_id = 3 AND abs(b.s - a.s) < 1e-3
  WHERE a.job_id = 1 AND a.s >= 2 AND a.sigma_p > 0 AND b.sigma_p > 0),
sp AS (
  SELECT db, job_id, count(*) n, avg(ln(sa / sb)) m, avg(ln(sa / sb) * ln(sa / sb)) m2,
         avg(la - lb) dl
  FROM pairs GROUP BY db, job_id),
w AS (
  SELECT 'implicit' AS db, job_id, step, L_direct FROM main.sample_data
  WHERE L_direct >= 4 AND s BETWEEN 9 AND 16.01
  UNION ALL SELECT 'validation', job_id, step, L_direct FROM v.sample_data
  WHERE job_id IN (1, 3) AND L_direct >= 4 AND s BETWEEN 9 AND 16.01),
prof AS (
  SELECT 'implicit' AS db, job_id, step, x, Ky, Kz FROM main.profile_data
  UNION ALL SELECT 'validation', job_id, step, x, Ky, Kz FROM v.profile_data
  WHERE job_id IN (1, 3)),
per AS (
  SELECT w.db, w.job_id, w.step, avg(p.Ky) ky, avg(p.Kz) kz
  FROM w JOIN prof p ON p.db = w.db AND p.job_id = w.job_id AND p.step = w.step
   AND p.x BETWEEN 0.25 * w.L_direct AND 0.75 * w.L_direct
  GROUP BY w.db, w.job_id, w.step),
k AS (
  SELECT db, job_id, count(*) nk, avg(ky) ky, sqrt(avg(ky * ky) - avg(ky) * avg(ky)) ky_sd,
         avg(kz) kz, sqrt(avg(kz * kz) - avg(kz) * avg(kz)) kz_sd
  FROM per GROUP BY db, job_id),
ov AS (
  SELECT 'implicit' AS db, job_id, max(max_overlap) mo FROM main.sample_data GROUP BY job_id
  UNION ALL SELECT 'validation', job_id, max(max_overlap) FROM v.sample_data
  WHERE job_id IN (1, 3) AND s <= 16.01 GROUP BY job_id)
SELECT r.db, r.id job, r.integrator, r.dt,
       round(exp(sp.m), 3) sigma_p_ratio, round(sqrt(sp.m2 - sp.m * sp.m), 3) log_sd,
       round(sqrt(sp.m2 - sp.m * sp.m) / sqrt(sp.n), 3) err_mean, sp.n,
       round(sp.dl, 2) L_direct_diff,
       round(k.ky, 3) Ky, round(k.ky_sd, 3) Ky_sd, round(k.kz, 3) Kz, round(k.kz_sd, 3) Kz_sd,
       k.nk, round(100 * ov.mo, 3) max_overlap_pct
FROM runs r LEFT JOIN sp ON sp.db = r.db AND sp.job_id = r.id
LEFT JOIN k ON k.db = r.db AND k.job_id = r.id
LEFT JOIN ov ON ov.db = r.db AND ov.job_id = r.id
ORDER BY r.db DESC, r.dt;"
