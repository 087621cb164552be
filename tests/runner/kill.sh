# kill.sh: a worker killed with SIGKILL loses nothing.  Three cases, each
# against an uninterrupted run of the same job (its own database):
#   1. kill -9 in the middle of the job, between checkpoints: the LONG job
#      (lib.sh), killed once it runs with a checkpoint on disk and sample
#      rows written, so the kill always lands mid-run;
#   2. killed in the middle of writing a checkpoint (GP_FAULT=ckpt-kill:3:
#      a half-written checkpoint.h5.tmp is left behind);
#   3. killed right after a checkpoint that then turns out torn
#      (GP_FAULT=ckpt-torn:3: checkpoint.h5 cut to half, .prev is good).
# (The faults of 2 and 3 come at the third checkpoint, a few hundred steps
# in, whatever the machine's speed: chunks start at 50 steps and at most
# double, and --checkpoint-every 0 checkpoints each one.)
# Each time a second worker, already polling, takes the job over once the
# lease expires and resumes from the newest valid checkpoint.  In 2 and 3
# it finishes the job, whose samples, profiles and summary must equal the
# reference bit for bit; in 1 the test stops it (SIGTERM) once it has gone
# past the step where the first worker died, and its sample rows must
# equal those of an uninterrupted run of the LONG job.  No duplicate or
# missing sample rows in any.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_kill
JOB=("${SMALL[@]}" --set s_max=4)
LEASE=3

q0() { "$G" enqueue --db "$1" "${JOB[@]}" >/dev/null 2>&1; }

q0 ref.db
"$G" work --db ref.db --until-empty 2>ref.log
check_eq "reference run done" "$(q ref.db "SELECT state FROM jobs WHERE id = 1")" done

# case NAME FAULT: the killed worker A (with GP_FAULT=FAULT, or, when FAULT
# is empty, running the LONG job and killed by the test) and the
# taking-over worker B.
run_case() {
  local name=$1 fault=$2 db=$1.db cut=
  mkdir "$name" && cd "$name" || return 1 # run directories sit next to the database
  if [ -n "$fault" ]; then
    q0 "$db"
    GP_FAULT=$fault "$G" work --db "$db" --until-empty --lease $LEASE --checkpoint-every 0 \
      2>"$name.a.log" &
  else
    "$G" enqueue --db "$db" "${LONG[@]}" >/dev/null 2>&1
    "$G" work --db "$db" --until-empty --lease $LEASE --checkpoint-every 0.3 2>"$name.a.log" &
  fi
  local a=$!
  await "$name: A claimed the job" 600 state_is "$db" 1 running
  # B polls (no --until-empty) and stops after one job.
  "$G" work --db "$db" --max-jobs 1 --lease $LEASE 2>"$name.b.log" &
  local b=$!
  if [ -z "$fault" ]; then
    await "$name: A runs the job, with a checkpoint on disk and 3 sample rows" 1200 \
      running_with "$db" 1 "$name".runs/job-1/checkpoint.h5 3
    kill -9 $a
    cut=$(last_row "$db" 1)
  fi
  { wait $a; } 2>/dev/null
  check_eq "$name: worker A died of SIGKILL" "$?" 137
  check "$name: A left the job running (its lease now expires)" state_is "$db" 1 running
  if [ "$fault" = "${fault#ckpt-kill}" ]; then :; else
    check "$name: a half-written checkpoint.h5.tmp is left" test -f "$name".runs/job-1/checkpoint.h5.tmp
  fi
  if [ -n "$cut" ]; then
    await "$name: B resumed the job and wrote sample rows past A's last (step $cut)" 3000 \
      rows_past "$db" 1 "$cut"
    kill -TERM $b
    wait $b
    check_eq "$name: worker B, stopped by the test, exit status" "$?" 0
    check_eq "$name: claimed once, taken over once, given back at the signal" \
      "$(q "$db" "SELECT group_concat(event, ' ') FROM (SELECT event FROM events WHERE job_id = 1
                   AND event IN ('claimed', 'taken_over', 'released', 'finished') ORDER BY id)")" \
      "claimed taken_over released"
  else
    await "$name: job done after the kill" 1200 state_is "$db" 1 done
    wait $b
    check_eq "$name: worker B exit status" "$?" 0
  fi
  check_match "$name: B took the job over" "$name.b.log" "job 1: taking over from .* \(lease expired\)"
  check_match "$name: B resumed from a checkpoint" "$name.b.log" "job 1: resuming from checkpoint.h5"
  if [ "$fault" != "${fault#ckpt-torn}" ]; then
    check_match "$name: torn checkpoint refused, .prev used" "$name.b.log" \
      "resuming from checkpoint.h5.prev"
    check_eq "$name: the fallback is recorded" \
      "$(q "$db" "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'resumed_prev'")" 1
  fi
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
  if [ -n "$cut" ]; then
    cd ..
    return
  fi
  check_eq "$name: claimed once, taken over once, finished once" \
    "$(q "$db" "SELECT group_concat(event, ' ') FROM (SELECT event FROM events WHERE job_id = 1
                 AND event IN ('claimed', 'taken_over', 'finished') ORDER BY id)")" \
    "claimed taken_over finished"
  check "$name: samples, profiles and summary equal the uninterrupted run" \
    same_results "$db" 1 ../ref.db 1
  cd ..
}

run_case mid ""
run_case ckptwrite ckpt-kill:3
run_case torn ckpt-torn:3
ref_long ref_long.db "$(last_row mid/mid.db 1)"
check "mid: sample rows equal the uninterrupted run's" same_samples mid/mid.db 1 ref_long.db 1
finish
