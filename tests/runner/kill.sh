# kill.sh: a worker killed with SIGKILL loses nothing.  Three cases, each
# against an uninterrupted run of the same job (its own database):
#   1. kill -9 in the middle of the job, between checkpoints;
#   2. killed in the middle of writing a checkpoint (GP_FAULT=ckpt-kill:3:
#      a half-written checkpoint.h5.tmp is left behind);
#   3. killed right after a checkpoint that then turns out torn
#      (GP_FAULT=ckpt-torn:3: checkpoint.h5 cut to half, .prev is good).
# Each time a second worker, already polling, takes the job over once the
# lease expires and resumes from the newest valid checkpoint; the job's
# samples, profiles and summary must equal the reference bit for bit, with
# no duplicate or missing sample rows.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_kill
JOB=("${SMALL[@]}" --set s_max=4)
LEASE=3

q0() { "$G" enqueue --db "$1" "${JOB[@]}" >/dev/null 2>&1; }

q0 ref.db
"$G" work --db ref.db --until-empty 2>ref.log
check_eq "reference run done" "$(q ref.db "SELECT state FROM jobs WHERE id = 1")" done

# case NAME FAULT: the killed worker A (with GP_FAULT=FAULT, or killed by
# the test at s > 2 when FAULT is empty) and the taking-over worker B.
run_case() {
  local name=$1 fault=$2 db=$1.db
  mkdir "$name" && cd "$name" || return 1 # run directories sit next to the database
  q0 "$db"
  if [ -n "$fault" ]; then
    GP_FAULT=$fault "$G" work --db "$db" --until-empty --lease $LEASE --checkpoint-every 0 \
      2>"$name.a.log" &
  else
    "$G" work --db "$db" --until-empty --lease $LEASE --checkpoint-every 0.3 2>"$name.a.log" &
  fi
  local a=$!
  wait_for 30 state_is "$db" 1 running
  # B polls (no --until-empty) and stops after one job.
  "$G" work --db "$db" --max-jobs 1 --lease $LEASE 2>"$name.b.log" &
  local b=$!
  if [ -z "$fault" ]; then
    wait_for 120 past_s "$db" 1 1.5
    check "$name: job under way (s = $(progress_s "$db" 1)) and checkpointed before the kill" \
      test -f "$name".runs/job-1/checkpoint.h5
    kill -9 $a
  fi
  { wait $a; } 2>/dev/null
  check_eq "$name: worker A died of SIGKILL" "$?" 137
  check "$name: A left the job running (its lease now expires)" state_is "$db" 1 running
  if [ "$fault" = "${fault#ckpt-kill}" ]; then :; else
    check "$name: a half-written checkpoint.h5.tmp is left" test -f "$name".runs/job-1/checkpoint.h5.tmp
  fi
  local t0=$SECONDS
  wait_for 120 state_is "$db" 1 done
  wait $b
  check_eq "$name: worker B exit status" "$?" 0
  check "$name: job done $((SECONDS - t0)) s after the kill" state_is "$db" 1 done
  check_match "$name: B took the job over" "$name.b.log" "job 1: taking over from .* \(lease expired\)"
  check_match "$name: B resumed from a checkpoint" "$name.b.log" "job 1: resuming from checkpoint.h5"
  if [ "$fault" != "${fault#ckpt-torn}" ]; then
    check_match "$name: torn checkpoint refused, .prev used" "$name.b.log" \
      "resuming from checkpoint.h5.prev"
    check_eq "$name: the fallback is recorded" \
      "$(q "$db" "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'resumed_prev'")" 1
  fi
  check_eq "$name: claimed once, taken over once, finished once" \
    "$(q "$db" "SELECT group_concat(event, ' ') FROM (SELECT event FROM events WHERE job_id = 1
                 AND event IN ('claimed', 'taken_over', 'finished') ORDER BY id)")" \
    "claimed taken_over finished"
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
  check "$name: samples, profiles and summary equal the uninterrupted run" \
    same_results "$db" 1 ../ref.db 1
  cd ..
}

run_case mid ""
run_case ckptwrite ckpt-kill:3
run_case torn ckpt-torn:3
finish
