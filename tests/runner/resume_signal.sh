# resume_signal.sh: SIGTERM (what a cluster scheduler sends before the time
# limit) and SIGINT make a worker checkpoint, give its job back to the queue
# and exit 0 within seconds; the next worker resumes from that checkpoint
# and ends with exactly the result of an uninterrupted run.  Also through
# `work --jobs 2`, whose parent forwards the signal to its workers.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_resume_signal
# s_max 12: about 3 s of an idle core, so the signal lands mid-job (at s_max 4
# an idle machine finished the job in 1 s, before the test saw s > 1.5)
JOB=("${SMALL[@]}" --set s_max=12)

mkdir ref && (cd ref && "$G" enqueue --db ref.db "${JOB[@]}" >/dev/null 2>&1 &&
  "$G" work --db ref.db --until-empty 2>ref.log)
check "reference run done" state_is ref/ref.db 1 done

# Stop the worker of db (pid) with signal sig once the job is under way.
stop_case() { # NAME SIGNAL
  local name=$1 sig=$2 db=$1.db
  mkdir "$name" && cd "$name" || return 1
  "$G" enqueue --db "$db" "${JOB[@]}" >/dev/null 2>&1
  # The default cadence (300 s): the only checkpoint is the signal's.
  "$G" work --db "$db" --until-empty --lease 3 2>"$name.a.log" &
  local a=$!
  wait_for 120 past_s "$db" 1 1.5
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
  "$G" work --db "$db" --until-empty 2>"$name.b.log"
  check_eq "$name: next worker exit status" "$?" 0
  check_match "$name: it resumed from the signal's checkpoint" "$name.b.log" \
    "job 1: resuming from checkpoint.h5 at step ${step:-none}\$"
  check "$name: job done" state_is "$db" 1 done
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
  check "$name: samples, profiles and summary equal the uninterrupted run" \
    same_results "$db" 1 ../ref/ref.db 1
  cd ..
}

stop_case term TERM
stop_case int INT

# work --jobs 2: SIGTERM to the parent stops both workers cleanly.
mkdir fork && cd fork || exit 1
"$G" enqueue --db f.db "${JOB[@]}" --set seed=1,2 >/dev/null 2>&1
"$G" work --db f.db --jobs 2 --until-empty --lease 3 2>a.log &
a=$!
wait_for 60 past_s f.db 1 1
wait_for 60 past_s f.db 2 1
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
"$G" work --db f.db --jobs 2 --until-empty 2>b.log
check_eq "fork: both finished after resuming" \
  "$(q f.db "SELECT group_concat(state) FROM jobs")|$(grep -c "resuming from checkpoint.h5 at" b.log)" \
  "done,done|2"
check "fork: job 1 (seed 1) equals the uninterrupted run" same_results f.db 1 ../ref/ref.db 1
cd ..
finish
