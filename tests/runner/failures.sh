# failures.sh: jobs that cannot go on do not block the queue.
#   1. A job whose checkpoint is not an HDF5 file and which has no older
#      one is marked failed, once (no retry loop), with a message naming the
#      file; the worker goes on with the next job and exits 1.
#   2. The same when both checkpoint.h5 and checkpoint.h5.prev are real
#      checkpoints torn in half (GP_FAULT=ckpt-torn:2 kills the worker right
#      after tearing the newest; the test tears .prev).
#   3. A job that keeps dying (GP_FAULT=ckpt-kill:1: SIGKILL in the middle
#      of its first checkpoint, every attempt) is given up after
#      max_attempts (5) claims: failed, "gave up after 5 attempts"; the
#      next job still runs.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_failures
JOB=("${SMALL[@]}" --set s_max=4)
LEASE=1
TINY=("${SMALL[@]}" --set s_max=1)
# add DB: job 1 (the one that goes wrong) and job 2, a tiny one after it
add() {
  "$G" enqueue --db "$1" "${JOB[@]}" >/dev/null 2>&1
  "$G" enqueue --db "$1" "${TINY[@]}" >/dev/null 2>&1
}
events() { # DB ID: the job's events, in order
  q "$1" "SELECT group_concat(event, ' ') FROM (SELECT event FROM events WHERE job_id = $2
           ORDER BY id)"
}
last_error() { q "$1" "SELECT last_error FROM jobs WHERE id = $2" >"$3"; } # DB ID FILE

# The worker after the fault: it fails job 1 (or gives it up) and runs job 2.
last_worker() { # NAME DB EXIT ERROR_REGEX EVENTS
  local name=$1 db=$2
  await "$name: job 1's lease is given back or has run out" 300 lease_over "$db" 1
  "$G" work --db "$db" --until-empty --lease $LEASE 2>"$name.last.log"
  check_eq "$name: the last worker's exit status" "$?" "$3"
  check "$name: job 1 failed" state_is "$db" 1 failed
  last_error "$db" 1 err.txt
  check_match "$name: job 1's error" err.txt "$4"
  check_eq "$name: job 1's events" "$(events "$db" 1)" "$5"
  check "$name: the queue went on: job 2 done" state_is "$db" 2 done
}

# ---- 1. garbage checkpoint, no older one: failed once, no loop, exit 1 ----
mkdir garbage && cd garbage || exit 1
add g.db
mkdir -p g.runs/job-1
printf 'not an HDF5 file\n' >g.runs/job-1/checkpoint.h5
last_worker garbage g.db 1 \
  "checkpoint .*/g.runs/job-1/checkpoint.h5 unreadable and no usable older one: .*no previous checkpoint" \
  "enqueued claimed failed"
"$G" status --db g.db >status.txt 2>&1
check_match "garbage: status lists the failure" status.txt "unreadable and no usable older one"
cd ..

# ---- 2. both checkpoints torn ----
mkdir torn && cd torn || exit 1
add t.db
GP_FAULT=ckpt-torn:2 "$G" work --db t.db --until-empty --lease $LEASE --checkpoint-every 0 \
  2>t.a.log
check_eq "torn: the faulty worker died of SIGKILL" "$?" 137
check "torn: it left checkpoint.h5 and .prev" test -f t.runs/job-1/checkpoint.h5.prev
size=$(stat -c %s t.runs/job-1/checkpoint.h5.prev)
truncate -s $((size / 2)) t.runs/job-1/checkpoint.h5.prev
last_worker torn t.db 1 \
  "checkpoint.h5 unreadable and no usable older one: .*; and the previous one: .*checkpoint.h5.prev" \
  "enqueued claimed taken_over failed"
cd ..

# ---- 3. a job that keeps dying ----
mkdir dying && cd dying || exit 1
add d.db
for k in 1 2 3 4 5; do
  # else this worker would claim job 2 (job 1 is leased)
  await "dying: job 1's lease has run out before attempt $k" 300 lease_over d.db 1
  GP_FAULT=ckpt-kill:1 "$G" work --db d.db --until-empty --lease $LEASE --checkpoint-every 0 \
    2>"d.$k.log"
  check_eq "dying: attempt $k died of SIGKILL" "$?" 137
  check_eq "dying: attempt $k counted" "$(q d.db "SELECT attempts FROM jobs WHERE id = 1")" "$k"
done
check_eq "dying: job 2 untouched meanwhile" "$(q d.db "SELECT state FROM jobs WHERE id = 2")" queued
# exit 0: the last worker ran job 2; job 1 was given up at its claim, not run
last_worker dying d.db 0 "^gave up after 5 attempts \(last worker .* lost its lease\)$" \
  "enqueued claimed taken_over taken_over taken_over taken_over gave_up"
cd ..
finish
