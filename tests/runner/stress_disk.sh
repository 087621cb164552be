# stress_disk.sh: a disk that fills up loses nothing.  Two cases, each
# against an uninterrupted run of the same job:
#   A. the disk fills during a checkpoint write;
#   B. the disk fills during a database write.
# How the disk fills (printed as "mode"):
#   tmpfs   (root, mount allowed): A puts the job's run directory on a 300 KB
#           tmpfs, so the third or fourth checkpoint (tmp + newest + .prev)
#           no longer fits; B puts the database on a 2 MB tmpfs (its run
#           directory linked out to the normal disk) and fills that tmpfs
#           with a file once the job runs with a checkpoint on disk and
#           sample rows written (there B's job is the LONG one of lib.sh,
#           so it is always mid-run then).
#   inject  (no mount): A uses GP_FAULT=ckpt-nospace:4 (the 4th checkpoint
#           save fails with ENOSPC before it writes); B uses GP_FAULT=db-full:2
#           (after the 2nd checkpoint the database may not grow by another
#           page: SQLite's own SQLITE_FULL, PRAGMA max_page_count).
#           RLIMIT_FSIZE is not used: when even the close of the failed
#           checkpoint cannot write (EFBIG past the limit), HDF5 1.10 crashes
#           on the half-closed file (docs/reliability.md).
# Either way, then: the worker exits 4 (A: file system) or 3 (B: database)
# with a message naming the path and saying there is no space; the job is released for a later retry (queued,
# or in B, if even the release cannot be written, running with a lease that
# runs out), not done, not failed; PRAGMA integrity_check is ok; no
# checkpoint.h5.tmp is left.  After space is freed, a worker resumes the job
# from its previous checkpoint and finishes it with samples, profiles and
# summary bitwise equal to the uninterrupted run -- except the LONG job of B
# in tmpfs mode, which the test stops (SIGTERM) once it has gone past the
# step where the disk filled, and whose sample rows must equal an
# uninterrupted run's.  The other faults come at a step, not at a time: A's
# at the third or fourth checkpoint, a few hundred steps in on any machine
# (chunks start at 50 steps, at most double, and each one is checkpointed),
# B's injected one at the first page the database needs after its second
# checkpoint (at the latest the job's final rows).
# The test never passes without filling a disk one way or the other.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_stress_disk
JOB=("${SMALL[@]}" --set s_max=4)
MOUNTS=()
cleanup() { for m in "${MOUNTS[@]}"; do umount "$m" 2>/dev/null; done; }
on_exit cleanup
try_mount() { # DIR SIZE
  mkdir -p "$1" && [ "$(id -u)" = 0 ] && mount -t tmpfs -o "size=$2" tmpfs "$1" 2>/dev/null &&
    MOUNTS+=("$PWD/$1")
}
mkdir probe
# GP_DISK_MODE=inject forces the fallback (to check it where mounting works)
if [ "${GP_DISK_MODE:-}" != inject ] && try_mount probe/m 64k; then MODE=tmpfs; else MODE=inject; fi
say "note: mode $MODE"

"$G" enqueue --db ref.db "${JOB[@]}" >/dev/null 2>&1
"$G" work --db ref.db --until-empty 2>ref.log
check_eq "reference run done" "$(q ref.db "SELECT state FROM jobs WHERE id = 1")" done

after_full() { # NAME DB RUNDIR EXIT_LOG: the checks once the worker has stopped
  local name=$1 db=$2 rd=$3 log=$4
  check_eq "$name: integrity_check" "$(q "$db" "PRAGMA integrity_check")" ok
  local st
  st=$(q "$db" "SELECT state FROM jobs WHERE id = 1")
  check "$name: job released for a later retry (state $st), not done, not failed" \
    test "$st" = queued -o "$st" = running
  if [ "$st" = running ]; then
    check_match "$name: the worker says the lease will run out" "$log" "its lease runs out"
  else
    check_eq "$name: a 'released' event" \
      "$(q "$db" "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'released'")" 1
  fi
  check "$name: a previous checkpoint is there" test -f "$rd/checkpoint.h5"
  check "$name: no checkpoint.h5.tmp left" test ! -e "$rd/checkpoint.h5.tmp"
}
resume() { # NAME DB
  local name=$1 db=$2
  await "$name: the lease is given back or has run out" 300 lease_over "$db" 1
  "$G" work --db "$db" --until-empty --lease 3 2>"$name.resume.log"
  check_eq "$name: after space is freed, the worker exits 0" "$?" 0
  check_match "$name: it resumed from the previous checkpoint" "$name.resume.log" \
    "job 1: resuming from checkpoint.h5"
  check "$name: job done" state_is "$db" 1 done
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
  check "$name: samples, profiles and summary equal the uninterrupted run" \
    same_results "$db" 1 "$PWD/ref.db" 1
}
resume_long() { # NAME DB: the same for the LONG job, stopped by the test
  local name=$1 db=$2 cut w
  await "$name: the lease is given back or has run out" 300 lease_over "$db" 1
  cut=$(last_row "$db" 1)
  "$G" work --db "$db" --until-empty --lease 1.5 2>"$name.resume.log" &
  w=$!
  await "$name: after space is freed, the job runs again, past its last sample row ($cut)" 3000 \
    rows_past "$db" 1 "$cut"
  kill -TERM $w
  wait $w
  check_eq "$name: the worker, stopped by the test, exits 0" "$?" 0
  check_match "$name: it resumed from the previous checkpoint" "$name.resume.log" \
    "job 1: resuming from checkpoint.h5"
  check "$name: no duplicate or missing sample rows" samples_complete "$db" 1
}

# ---- A. full during a checkpoint write ----
mkdir -p A/a.runs
"$G" enqueue --db A/a.db "${JOB[@]}" >/dev/null 2>&1
# lease 30: a heartbeat every 5 s, so the database hardly grows meanwhile
if [ $MODE = tmpfs ]; then
  try_mount A/a.runs 300k || { say "FAIL A: mount"; FAILS=$((FAILS + 1)); }
  "$G" work --db A/a.db --until-empty --lease 30 --checkpoint-every 0 2>A.log
  rc=$?
else
  GP_FAULT=ckpt-nospace:4 "$G" work --db A/a.db --until-empty --lease 30 --checkpoint-every 0 \
    2>A.log
  rc=$?
fi
check_eq "A: the worker exits 4" "$rc" 4
check_match "A: the message names the checkpoint and says there is no space" A.log \
  "grainpress: job 1 released for a later retry: writing checkpoint [^ ]*A/a\.runs/job-1/checkpoint\.h5: no space left on the device"
if [ $MODE = tmpfs ]; then
  check_match "A: ... from the file system: ENOSPC" A.log "No space left on device"
else
  check_match "A: ... injected ENOSPC" A.log "injected failure: No space left on device"
fi
check "A: the disk filled mid-run (step $(q A/a.db "SELECT progress_step FROM jobs WHERE id = 1"))" \
  test "$(q A/a.db "SELECT coalesce(progress_step, 0) FROM jobs WHERE id = 1")" -gt 0
after_full A A/a.db A/a.runs/job-1 A.log
[ $MODE = tmpfs ] && mount -o remount,size=16m A/a.runs
resume A A/a.db

# ---- B. full during a database write ----
mkdir -p B/fs B/runs
if [ $MODE = tmpfs ]; then
  try_mount B/fs 2m || { say "FAIL B: mount"; FAILS=$((FAILS + 1)); }
  ln -s "$PWD/B/runs" B/fs/b.runs # the run directory on the normal disk
  "$G" enqueue --db B/fs/b.db "${LONG[@]}" >/dev/null 2>&1
  "$G" work --db B/fs/b.db --until-empty --lease 1.5 --checkpoint-every 0.5 2>B.log &
  w=$!
  await "B: the job runs, with a checkpoint on disk and 2 sample rows" 1200 \
    running_with B/fs/b.db 1 B/runs/job-1/checkpoint.h5 2
  dd if=/dev/zero of=B/fs/filler bs=4k 2>/dev/null # until the tmpfs is full
  wait $w
  rc=$?
else
  "$G" enqueue --db B/fs/b.db "${JOB[@]}" >/dev/null 2>&1
  ln -s "$PWD/B/runs" B/fs/b.runs
  GP_FAULT=db-full:2 "$G" work --db B/fs/b.db --until-empty --lease 1.5 --checkpoint-every 0 \
    2>B.log
  rc=$?
fi
check_eq "B: the worker exits 3 (a database write failed)" "$rc" 3
check_match "B: the message names the database and says there is no space" B.log \
  "grainpress: database [^ ]*B/fs/b\.db: [^:]+: database or disk is full \(no space left on the device\)"
rm -f B/fs/filler
after_full B B/fs/b.db B/runs/job-1 B.log
if [ $MODE = tmpfs ]; then
  resume_long B B/fs/b.db
  ref_long ref_long.db "$(last_row B/fs/b.db 1)"
  check "B: sample rows equal the uninterrupted run's" same_samples B/fs/b.db 1 ref_long.db 1
else
  resume B B/fs/b.db
fi
finish
