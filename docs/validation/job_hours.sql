-- job_hours.sql: what each finished job took, from the queue's own events:
-- the worker hours (the sum over its claims of claim -> release, finish or
-- failure; the time between a stop and the next day's resume is not
-- counted), its steps (the last step it reached), and the steps per second
-- of worker time.  Particle-steps per second are steps/s times the job's
-- grain count (`grainpress cost` prints N for the job's parameters).  The
-- workers shared the machine with whatever else ran: a job's rate is that
-- of its day's load, not of a quiet core.
--   sqlite3 -header -column DB < docs/validation/job_hours.sql
WITH ev AS (
  SELECT job_id, event, at,
         lead(at) OVER (PARTITION BY job_id ORDER BY id) AS next_at,
         lead(event) OVER (PARTITION BY job_id ORDER BY id) AS next_event
  FROM events
  WHERE event IN ('claimed', 'released', 'finished', 'failed', 'lost', 'taken_over')
),
run AS (
  SELECT job_id, count(*) AS claims, sum(next_at - at) AS seconds
  FROM ev
  WHERE event = 'claimed' AND next_event IN ('released', 'finished', 'failed')
  GROUP BY job_id
)
SELECT j.id AS job, j.sweep, j.integrator, printf('%.4g', j.dt) AS dt, j.seed,
       run.claims, round(run.seconds / 3600.0, 3) AS worker_hours,
       j.progress_step AS steps, round(j.progress_step / run.seconds, 1) AS steps_per_s
FROM jobs j JOIN run ON run.job_id = j.id
WHERE j.state = 'done'
ORDER BY j.id;
