# priority_cancel.sh: priorities through the CLI, and cancelling a running
# job.
#   1. enqueue --priority N and the job-file key priority set the claim
#      order (highest first, then the oldest); a duplicate enqueue with
#      another priority changes it and says so; a done job's is left alone;
#      a bad --priority is refused with nothing written.  (The jobs here
#      fail at once on a garbage checkpoint: the order of the claims is
#      what is tested, without the cost of running them.)
#   2. grainpress cancel on a job a worker is running (the LONG job of
#      lib.sh, cancelled once it runs with a checkpoint on disk and sample
#      rows, so it is always mid-run): the worker drops it at its next
#      heartbeat (state cancelled, not done, its checkpoint kept) and goes
#      on with the next job; grainpress retry brings it back, a worker
#      resumes it from that checkpoint and, once past the step where it was
#      cancelled, is stopped by the test; its sample rows equal those of an
#      uninterrupted run of the same job.
#   3. grainpress run whose job (LONG) is cancelled while it runs exits 1
#      and says the job's state.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_priority_cancel
JOB=("${SMALL[@]}" --set s_max=4)
TINY=("${SMALL[@]}" --set s_max=1)
njobs() { q "$1" "SELECT count(*) FROM jobs"; }

# ---- 1. priorities ----
"$G" enqueue --db p.db "${JOB[@]}" --set seed=1 >/dev/null 2>&1
"$G" enqueue --db p.db "${JOB[@]}" --set seed=2 --priority 7 >/dev/null 2>&1
printf '[job third]\npriority = 3\nD = 2\nW = 4\nphi0 = 0.4\nI = 0.3\nt_settle = 1\ns_max = 4\nseed = 3\n' \
  >third.ini
"$G" enqueue --db p.db third.ini >/dev/null 2>&1
check_eq "priorities stored (default 0, --priority 7, file key 3)" \
  "$(q p.db "SELECT group_concat(id || ':' || priority, ' ') FROM (SELECT * FROM jobs ORDER BY id)")" \
  "1:0 2:7 3:3"

"$G" enqueue --db p.db "${JOB[@]}" --set seed=1 --priority 5 >out.txt 2>err.txt
check_eq "duplicate, other priority: exit 0" "$?" 0
check_eq "duplicate: no id printed" "$(cat out.txt)" ""
check_match "duplicate: says the priority changed" err.txt \
  "job 1 already present \(queued\).*not added; priority changed from 0 to 5"
check_eq "duplicate: still 3 jobs, job 1 at 5" \
  "$(njobs p.db) $(q p.db "SELECT priority FROM jobs WHERE id = 1")" "3 5"
"$G" enqueue --db p.db "${JOB[@]}" --set seed=1 --priority 5 >/dev/null 2>err.txt
check_match "duplicate, same priority: says so" err.txt "job 1 already present.*; priority 5 already"
"$G" enqueue --db p.db third.ini >/dev/null 2>err.txt
check_match "the file again: its key, unchanged" err.txt "job 3 already present.*; priority 3 already"
"$G" enqueue --db p.db "${JOB[@]}" --set seed=2 >/dev/null 2>err.txt
check_eq "duplicate without --priority: priority kept" \
  "$(q p.db "SELECT priority FROM jobs WHERE id = 2")" 7
"$G" enqueue --db p.db --priority -4 third.ini >/dev/null 2>err.txt
check_match "--priority overrides the file's key" err.txt "job 3 .*priority changed from 3 to -4"
check_eq "priorities set and changed are events" \
  "$(q p.db "SELECT group_concat(job_id || ' ' || detail, ', ') FROM (SELECT * FROM events
              WHERE event = 'priority' ORDER BY id)")" "2 0 -> 7, 3 0 -> 3, 1 0 -> 5, 3 3 -> -4"
"$G" show --db p.db 3 >show.txt 2>&1
check_match "show gives the priority" show.txt "^  priority +-4$"

for badp in 1.5 x 1000001 ""; do
  "$G" enqueue --db p.db "${JOB[@]}" --set seed=9 --priority "$badp" >/dev/null 2>err.txt
  check_eq "--priority '$badp': exit 2" "$?" 2
  check_match "--priority '$badp': message" err.txt \
    "--priority $badp: must be an integer in \[-1000000, 1000000\]"
done
printf '[job]\nD = 2\npriority = 1, 2\n' >badprio.ini
"$G" enqueue --db p.db third.ini badprio.ini >/dev/null 2>err.txt
check_eq "priority list in a file: exit 2" "$?" 2
check_match "priority list: message names file and line" err.txt \
  "badprio.ini line 3: priority = 1, 2: must be one integer"
check_eq "bad priorities: nothing written" \
  "$(njobs p.db) $(q p.db "SELECT group_concat(priority, ' ') FROM (SELECT * FROM jobs ORDER BY id)")" \
  "3 5 7 -4"

for k in 1 2 3; do mkdir -p p.runs/job-$k && printf 'garbage\n' >p.runs/job-$k/checkpoint.h5; done
"$G" work --db p.db --until-empty 2>work.log
check_eq "work: exit 1 (the jobs failed, as they should here)" "$?" 1
check_eq "claimed by priority: 2 (7), 1 (5), 3 (-4)" \
  "$(q p.db "SELECT group_concat(job_id, ' ') FROM (SELECT job_id FROM events
              WHERE event = 'claimed' ORDER BY id)")" "2 1 3"
q p.db "UPDATE jobs SET state = 'done' WHERE id = 1" # stands for a finished job
"$G" enqueue --db p.db "${JOB[@]}" --set seed=1 --priority 9 >/dev/null 2>err.txt
check_match "done job: priority left, and said so" err.txt \
  "job 1 already present \(done\).*done, so its priority is left as it was"
check_eq "done job: priority still 5" "$(q p.db "SELECT priority FROM jobs WHERE id = 1")" 5

# ---- 2. cancel a running job, then retry it ----
mkdir cancel && cd cancel || exit 1 # run directories sit next to the database
"$G" enqueue --db c.db "${LONG[@]}" >/dev/null 2>&1
"$G" enqueue --db c.db "${TINY[@]}" --set seed=2 >/dev/null 2>&1 # the next job
# Lease 1.5 s: a heartbeat every 0.5 s, at which the worker sees the cancel.
"$G" work --db c.db --until-empty --lease 1.5 --checkpoint-every 0.2 2>a.log &
a=$!
await "job 1 under way, with a checkpoint on disk and 2 sample rows" 1200 \
  running_with c.db 1 c.runs/job-1/checkpoint.h5 2
"$G" cancel --db c.db 1 >cancel.txt 2>&1
check_eq "cancel: exit 0" "$?" 0
check_match "cancel: says so" cancel.txt "^job 1 cancelled$"
await "the worker went on to job 2 and finished it" 1200 state_is c.db 2 done
wait $a
check_eq "the worker exited 0" "$?" 0
check "job 1 is cancelled" state_is c.db 1 cancelled
check_match "the worker dropped job 1 at its heartbeat" a.log \
  "job 1: no longer this worker's \(cancelled\); dropping it at step [0-9]+, its last checkpoint kept"
check_eq "job 1: not finished, no summary" \
  "$(q c.db "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'finished'")
$(q c.db "SELECT count(*) FROM summaries WHERE job_id = 1")" "0
0"
check "job 1: checkpoint kept" test -f c.runs/job-1/checkpoint.h5
"$G" status --db c.db >status.txt 2>&1
check_match "status counts it" status.txt "done 1  failed 0  cancelled 1"
"$G" cancel --db c.db 2 >/dev/null 2>err.txt
check_eq "cancel a done job: exit 2" "$?" 2
check_match "cancel a done job: says why" err.txt "job 2 is done: cancelled applies to"

cut=$(last_row c.db 1)
"$G" retry --db c.db 1 >retry.txt 2>&1
check_eq "retry: exit 0" "$?" 0
check_match "retry: queued again" retry.txt "^job 1 queued$"
"$G" work --db c.db --until-empty --lease 1.5 2>b.log &
b=$!
await "the retried job runs again, past its last sample row (step $cut)" 3000 rows_past c.db 1 "$cut"
kill -TERM $b
wait $b
check_eq "second worker, stopped by the test: exit 0" "$?" 0
check_match "resumed from the kept checkpoint" b.log "job 1: resuming from checkpoint.h5 at step [1-9]"
check "no duplicate or missing sample rows" samples_complete c.db 1
cd ..
ref_long ref.db "$(last_row cancel/c.db 1)"
check "cancelled + retried run: sample rows equal the uninterrupted run's" \
  same_samples cancel/c.db 1 ref.db 1

# ---- 3. grainpress run whose job is cancelled meanwhile: exit 1, says so ----
mkdir run && cd run || exit 1
"$G" run --db r.db "${LONG[@]}" --lease 1.5 >run.out 2>run.err &
r=$!
await "run: the job under way (a sample row written)" 1200 rows_past r.db 1 0
"$G" cancel --db r.db 1 >/dev/null 2>&1
wait $r
check_eq "run, cancelled meanwhile: exit 1" "$?" 1
check_match "run: says what became of the job" run.err \
  "grainpress run: job 1 did not finish here: it is cancelled now"
check_eq "run: no summary printed" "$(cat run.out)" ""
cd ..
finish
