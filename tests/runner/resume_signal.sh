# resume_signal.sh: SIGTERM (what a cluster scheduler sends before the time
# limit) and SIGINT make a worker checkpoint, give its job back to the queue
# and exit 0 within seconds; the next worker resumes from that checkpoint
# and its sample rows equal those of an uninterrupted run.  Also through
# `work --jobs 2`, whose parent forwards the signal to its workers.
# The jobs are LONG (lib.sh): signalled once they run and have written
# sample rows, so the signal always lands mid-run, and the resumed workers
# are stopped by the test once past the step of the signal.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_resume_signal
running_rows() { state_is "$1" "$2" running && [ "$(nrows "$1" "$2")" -ge "$3" ]; } # DB ID N

# Resume the jobs of db (ids...) with one worker per job until each has
# sample rows past the step it had; then stop it (SIGTERM).
resume_past() { # NAME DB JOBS ID...
  local name=$1 db=$2 n=$3 id cut=() k=0 b
  shift 3
  for id in "$@"; do cut[$id]=$(last_row "$db" "$id"); done
  "$G" work --db "$db" --jobs "$n" --until-empty --lease 1.5 2>"$name.b.log" &
  b=$!
  for id in "$@"; do
    await "$name: job $id resumed, sample rows past step ${cut[$id]}" 3000 \
      rows_past "$db" "$id" "${cut[$id]}"
  done
  kill -TERM $b
  wait $b
  check_eq "$name: the next worker, stopped by the test: exit 0" "$?" 0
}

# Stop the worker of db with signal sig once the job is under way.
stop_case() { # NAME SIGNAL
  local name=$1 sig=$2 db=$1.db
  mkdir "$name" && cd "$name" || return 1
  "$G" enqueue --db "$db" "${LONG[@]}" >/dev/null 2>&1
  # The default cadence (300 s): the only checkpoint is the signal's.
  "$G" work --db "$db" --until-empty --lease 3 2>"$name.a.log" &
  local a=$!
  await "$name: the job runs and has written 2 sample rows" 1200 running_rows "$db" 1 2
  check "$name: no checkpoint before the signal" test ! -e "$name".runs/job-1/checkpoint.h5
  local t0=$(date +%s.%N)
  kill -"$sig" $a
  wait $a
  local rc=$? t1=$(date +%s.%N)
  check_eq "$name: worker exit status" "$rc" 0
  check "$name: exited $(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.2f", b - a }') s after the signal (< 5 s)" \
    awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(b - a < 5) }'
  check "$name: job back in the queue" state_is "$db" 1 queued
  check_eq "$name: no worker, no lease, attempts not counted" \
    "$(q "$db" "SELECT coalesce(worker, '-'), coalesce(lease_expires, '-'), attempts FROM jobs")" "-|-|0"
  check "$name: a fresh checkpoint was written" test -s "$name".runs/job-1/checkpoint.h5
  check_match "$name: the worker says where it stopped" "$name.a.log" \
    "job 1: signal [0-9]+: checkpointed at step [0-9]+ and released"
  local step
  step=$(sed -nE 's/.*checkpointed at step ([0-9]+) and released.*/\1/p' "$name.a.log")
  check_eq "$name: release recorded" \
    "$(q "$db" "SELECT event || ' ' || detail FROM events WHERE job_id = 1 ORDER BY id DESC LIMIT 1")" \
    "released signal"
  resume_past "$name" "$db" 1 1
  check_match "$name: it resumed from the signal's checkpoint" "$name.b.log" \
    "job 1: resuming from checkpoint.h5 at step ${step:-none}\$"
  check_eq "$name: the resume is an event with its step" \
    "$(q "$db" "SELECT detail FROM events WHERE job_id = 1 AND event = 'resumed'")" \
    "step ${step:-none}"
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
  cd ..
}

stop_case term TERM
stop_case int INT

# work --jobs 2: SIGTERM to the parent stops both workers cleanly.
mkdir fork && cd fork || exit 1
"$G" enqueue --db f.db "${LONG[@]}" --set seed=1,2 >/dev/null 2>&1
"$G" work --db f.db --jobs 2 --until-empty --lease 3 2>a.log &
a=$!
await "fork: job 1 runs and has written 2 sample rows" 1200 running_rows f.db 1 2
await "fork: job 2 runs and has written 2 sample rows" 1200 running_rows f.db 2 2
t0=$SECONDS
kill -TERM $a
wait $a
check_eq "fork: parent exit status" "$?" 0
check "fork: stopped within 5 s" test $((SECONDS - t0)) -le 5
check_eq "fork: both jobs back in the queue" "$(q f.db "SELECT group_concat(state) FROM jobs")" \
  "queued,queued"
check_eq "fork: both released by a signal" \
  "$(q f.db "SELECT count(*) FROM events WHERE event = 'released' AND detail = 'signal'")" 2
check "fork: both checkpointed" test -s f.runs/job-1/checkpoint.h5 -a -s f.runs/job-2/checkpoint.h5
resume_past fork f.db 2 1 2
check_eq "fork: both resumed from their checkpoints" \
  "$(grep -c "resuming from checkpoint.h5 at" fork.b.log)" 2
for id in 1 2; do
  check "fork: job $id: no duplicate or missing sample rows" samples_complete f.db $id
done
cd ..

upto=0
for db in term/term.db int/int.db fork/f.db; do
  n=$(last_row $db 1)
  [ "$n" -gt $upto ] && upto=$n
done
ref_long ref.db $upto
for db in term/term.db int/int.db fork/f.db; do
  check "${db%%/*}: sample rows equal the uninterrupted run's" same_samples $db 1 ref.db 1
done
finish
