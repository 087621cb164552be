-- ky_by_plug.sql: K_y and K_z in bins of the plug length L_direct / D, per
-- job, close to how the summary takes them: each sample's mean over its plug's middle
-- half (L/4 <= x <= 3L/4; here the plain mean of the bins, the summary
-- integrates them), then the mean +- std over the samples of a bin.
--   sqlite3 -header -column DB < docs/validation/ky_by_plug.sql
-- Jobs: the done ones; filter with the WHERE of the first CTE.
WITH job AS (
  SELECT id, D, W FROM jobs WHERE state = 'done'
),
smp AS (
  SELECT d.job_id, d.step, d.L_direct, job.D, job.W,
         CAST(d.L_direct / job.D AS INTEGER) AS bin
  FROM sample_data d JOIN job ON job.id = d.job_id
  WHERE d.L_direct >= 2 * job.D AND d.L_direct <= 10 * job.D
),
per AS (
  SELECT smp.job_id, smp.D, smp.W, smp.bin, avg(p.Ky) AS ky, avg(p.Kz) AS kz
  FROM smp JOIN profile_data p ON p.job_id = smp.job_id AND p.step = smp.step
  WHERE p.x >= 0.25 * smp.L_direct AND p.x <= 0.75 * smp.L_direct
  GROUP BY smp.job_id, smp.step
)
SELECT job_id, W, D, bin AS "L/D from", count(*) AS n,
       round(avg(ky), 3) AS Ky,
       round(sqrt(max(avg(ky * ky) - avg(ky) * avg(ky), 0)), 3) AS Ky_sd,
       round(avg(kz), 3) AS Kz,
       round(sqrt(max(avg(kz * kz) - avg(kz) * avg(kz), 0)), 3) AS Kz_sd
FROM per GROUP BY job_id, bin ORDER BY job_id, bin;
