# stress_workers.sh: eight workers on one database, 40 tiny jobs, no faults.
# Every job is claimed once and finished once by the worker that claimed it
# (none taken over, released or retried), every worker exits 0: none gives
# up on a busy database (SQLITE_BUSY), as the busy handler retries with a
# bounded, jittered wait.  Then the bound itself: a lock held by another
# process makes a writer log that it waits (after 2 s) and, once the lock
# is let go (after that line), go on; with GP_BUSY_TIMEOUT=1 the writer
# gives up while the lock is held, with exit 3 and a message saying so.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_stress_workers
N=40
W=8
seeds=$(seq -s, 1 $N)
"$G" enqueue --db w.db "${SMALL[@]}" --set s_max=1 --set seed="$seeds" >ids.txt 2>enq.log
check_eq "$N jobs enqueued" "$(wc -l <ids.txt)" $N
t0=$SECONDS
pids=()
for k in $(seq 1 $W); do
  # short lease: a heartbeat (a write) every 0.5 s per worker, more contention
  "$G" work --db w.db --until-empty --lease 1.5 --checkpoint-every 0 2>"w$k.log" &
  pids+=($!)
done
codes=""
for p in "${pids[@]}"; do
  wait "$p"
  codes="$codes$? "
done
say "note: $W workers, $N jobs: $((SECONDS - t0)) s"
check_eq "all $W workers exit 0" "$codes" "$(printf '0 %.0s' $(seq 1 $W))"
check "no worker gave up on a busy or locked database" \
  test "$(cat w*.log | grep -Eci 'giving up|database is locked|SQLITE_BUSY|busy')" = 0
check_eq "every job done" "$(q w.db "SELECT count(*) FROM jobs WHERE state = 'done'")" $N
check_eq "each job claimed once, finished once, never taken over or released" \
  "$(q w.db "SELECT count(*) FROM jobs j WHERE
       (SELECT count(*) FROM events e WHERE e.job_id = j.id AND event = 'claimed') = 1 AND
       (SELECT count(*) FROM events e WHERE e.job_id = j.id AND event = 'finished') = 1 AND
       (SELECT count(*) FROM events e WHERE e.job_id = j.id
          AND event IN ('taken_over', 'released', 'failed', 'gave_up')) = 0")" $N
check_eq "each job finished by the worker that claimed it" \
  "$(q w.db "SELECT count(*) FROM events c JOIN events f ON f.job_id = c.job_id
              WHERE c.event = 'claimed' AND f.event = 'finished' AND f.worker = c.worker")" $N
check_eq "attempts: one each" "$(q w.db "SELECT group_concat(DISTINCT attempts) FROM jobs")" 1
check_eq "one summary per job" "$(q w.db "SELECT count(*) FROM summaries")" $N
bad=0
for id in $(q w.db "SELECT id FROM jobs"); do samples_complete w.db "$id" || bad=$((bad + 1)); done
check_eq "jobs with duplicate or missing sample rows" $bad 0
nw=$(q w.db "SELECT count(DISTINCT worker) FROM events WHERE event = 'claimed'")
say "note: jobs per worker: $(q w.db "SELECT group_concat(n, ' ') FROM (SELECT count(*) n FROM events
                                     WHERE event = 'claimed' GROUP BY worker ORDER BY n DESC)")"
check "the jobs were shared ($nw of $W workers claimed some)" test "$nw" -ge 4

# A lock held by another process: the sqlite3 shell in an open BEGIN
# IMMEDIATE, fed through a pipe, until the test lets it go.
locked() { ! sqlite3 w.db "PRAGMA busy_timeout = 0; BEGIN IMMEDIATE; ROLLBACK;" 2>/dev/null; }
hold() {
  rm -f lock.fifo && mkfifo lock.fifo
  sqlite3 w.db <lock.fifo >/dev/null 2>&1 &
  holder=$!
  exec 7>lock.fifo
  printf '.timeout 5000\nBEGIN IMMEDIATE;\n' >&7
  await "another process holds the database's lock" 300 locked
}
release() { printf 'COMMIT;\n' >&7; exec 7>&-; wait $holder; }
hold
"$G" enqueue --db w.db "${SMALL[@]}" --set s_max=1 --set seed=100 >wait.out 2>wait.log &
e=$!
await "a writer that meets the lock waits, and says so after 2 s" 600 \
  grep -q "waiting for another process's lock" wait.log
release
wait $e
check_eq "once the lock is let go, the writer succeeds" "$?" 0
check_match "the long wait is logged" wait.log \
  "database w.db: waiting for another process's lock \([0-9.]+ s so far, at most 60 s\)"
hold
GP_BUSY_TIMEOUT=1 "$G" enqueue --db w.db "${SMALL[@]}" --set s_max=1 --set seed=101 \
  >bound.out 2>bound.log
check_eq "GP_BUSY_TIMEOUT=1 and the lock held: exit 3" "$?" 3
release
check_match "the message says it gave up" bound.log \
  "database w.db: still locked by another process after 1\.[0-9] s; giving up \(GP_BUSY_TIMEOUT=1\)"
check_eq "the bounded writer changed nothing" "$(q w.db "SELECT count(*) FROM jobs WHERE seed = 101")" 0
finish
