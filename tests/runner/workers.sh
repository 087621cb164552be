# workers.sh: several workers on one database finish a sweep with every job
# done exactly once: none claimed twice, none lost, none taken over, each
# finished by the worker that claimed it.  Two workers come from
# `work --jobs 2` (forked), a third is a separate process started beside it.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_workers
N=7
"$G" enqueue --db w.db "${SMALL[@]}" --set s_max=2 --set seed=1,2,3,4,5,6,7 >ids.txt 2>enq.log
check_eq "sweep enqueued" "$(wc -l <ids.txt)" $N
# and a job that fails (its grains overlap the piston beyond overlap_max):
# it is marked failed with its error and does not block the others.
"$G" enqueue --db w.db "${SMALL[@]}" --set s_max=2 --set overlap_max=0.001 >/dev/null 2>&1

# The first job on a terminal (script(1) gives it one): a live progress line.
if command -v script >/dev/null; then
  script -qec "'$G' work --db w.db --until-empty --max-jobs 1" /dev/null >tty.log
  check_match "terminal: a progress line (job, s / s_max, L, L_direct, sigma_n^p, rate, ETA)" tty.log \
    $'\r\033\\[Kjob 1  s [0-9.]+ / 2.00  L ([0-9.]+|-)  L_direct ([0-9.]+|-)  sigma_n\\^p [-0-9.e+]+  [0-9.e+]+ particle-steps/s  ETA [0-9]+:[0-9]{2}:[0-9]{2}'
else
  "$G" work --db w.db --until-empty --max-jobs 1 2>one.log
fi
check_eq "--max-jobs 1: one job done, the rest queued" \
  "$(q w.db "SELECT sum(state = 'done') || ' ' || sum(state = 'queued') FROM jobs")" "1 $N"

"$G" work --db w.db --jobs 2 --until-empty --lease 5 2>fork.log &
a=$!
"$G" work --db w.db --until-empty --lease 5 2>solo.log &
b=$!
wait $a
ra=$?
wait $b
rb=$?
check_eq "exit status 1 from the worker that ran the failing job, 0 from the other" \
  "$(echo $ra $rb | tr ' ' '\n' | sort | tr '\n' ' ')" "0 1 "
check_eq "the failing job: failed, with the grain, the piston and the limit in its error" \
  "$(q w.db "SELECT state, attempts, last_error LIKE '%grain % overlaps the piston%overlap_max = 0.001%'
              FROM jobs WHERE id = $((N + 1))")" "failed|1|1"
check "not a terminal: plain log lines, no progress line" \
  test "$(cat fork.log solo.log | grep -c $'\r')" = 0 -a "$(grep -c ' job [0-9]*: claimed' solo.log)" -ge 1

check_eq "every other job done" "$(q w.db "SELECT group_concat(DISTINCT state) FROM jobs WHERE id <= $N")" done
check_eq "each job claimed once, finished once, never taken over" \
  "$(q w.db "SELECT count(*) FROM jobs j WHERE id <= $N AND
       (SELECT count(*) FROM events e WHERE e.job_id = j.id AND event = 'claimed') = 1 AND
       (SELECT count(*) FROM events e WHERE e.job_id = j.id AND event = 'finished') = 1 AND
       (SELECT count(*) FROM events e WHERE e.job_id = j.id AND event = 'taken_over') = 0")" $N
check_eq "each job finished by the worker that claimed it" \
  "$(q w.db "SELECT count(*) FROM events c JOIN events f ON f.job_id = c.job_id
              WHERE c.event = 'claimed' AND f.event = 'finished' AND f.worker = c.worker")" $N
check_eq "attempts: one each" "$(q w.db "SELECT group_concat(DISTINCT attempts) FROM jobs")" 1
check_eq "the failure is an event" "$(q w.db "SELECT count(*) FROM events WHERE event = 'failed'")" 1
nw=$(q w.db "SELECT count(DISTINCT worker) FROM events WHERE event = 'claimed'")
check "$nw workers shared the sweep (at least 3: one, then two forked and one beside them)" \
  test "$nw" -ge 3
# A worker runs one job at a time: its claims and finishes alternate.
check_eq "no worker held two jobs at once" \
  "$(q w.db "SELECT count(*) FROM events a JOIN events b ON a.worker = b.worker AND b.id > a.id
              AND b.event = 'claimed' AND a.event = 'claimed'
              WHERE NOT EXISTS (SELECT 1 FROM events f WHERE f.worker = a.worker
                                AND f.event IN ('finished', 'failed') AND f.id > a.id AND f.id < b.id)")" 0
check_eq "summaries: one per job" "$(q w.db "SELECT count(*) FROM summary")" $N
bad=0
for id in $(q w.db "SELECT id FROM jobs WHERE id <= $N"); do samples_complete w.db "$id" || bad=$((bad + 1)); done
check_eq "jobs with duplicate or missing sample rows" $bad 0
check_eq "every seed the same number of samples" \
  "$(q w.db "SELECT count(DISTINCT n) FROM (SELECT count(*) n FROM sample_data WHERE job_id <= $N GROUP BY job_id)")" 1

# grainpress run: one job in the foreground, then found done, not run again.
"$G" run --db r.db "${SMALL[@]}" --set s_max=2 >run1.out 2>run1.log
check_eq "run: exit status" "$?" 0
check_match "run: prints the job's summary" run1.out "^  n_samples +[0-9]+$"
"$G" run --db r.db "${SMALL[@]}" --set s_max=2 >run2.out 2>run2.log
check_eq "run again: exit status" "$?" 0
check_match "run again: done already, not rerun" run2.log "job 1 has these parameters and is done already"
check_eq "run again: one claim in all" "$(q r.db "SELECT count(*) FROM events WHERE event = 'claimed'")" 1
finish
