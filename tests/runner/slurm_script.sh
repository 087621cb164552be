# slurm_script.sh: `grainpress slurm` without a cluster: the batch script
# it writes (every #SBATCH line the issue asks for, the exec'd worker on the
# same database), its errors for bad values (exit 2, naming the value), and
# the script run by bash as Slurm would run it: SIGUSR1 (what
# --signal=B:USR1@120 sends before the time limit) reaches the worker
# through the exec and is handled like SIGTERM: checkpoint, give the job
# back, exit 0; the worker id carries the host, the array job and task and
# the restart count; the next task resumes the job, and its sample rows
# equal those of an uninterrupted run.  The job is LONG (lib.sh): USR1 is
# sent once it runs and has written sample rows, so it always lands
# mid-run, and the next task is stopped the same way once past that step.
# --submit without sbatch on PATH fails clearly.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_slurm_script
JOB=("${LONG[@]}")

"$G" slurm --help >help.out
check_eq "--help exit status" "$?" 0
check_match "--help names the options" help.out "--tasks N.*--threads T|--submit"
bad() { # EXPECTED-MESSAGE ARGS...: exit 2 and the message on stderr
  local want=$1
  shift
  "$G" slurm --db s.db "$@" >/dev/null 2>bad.err
  local rc=$?
  check_eq "slurm $*: exit 2" "$rc" 2
  check_match "slurm $*: says why" bad.err "$want"
}
bad "give --tasks N"
bad "--tasks 0: must be an integer in 1..10000" --tasks 0
bad "--tasks x: must be an integer" --tasks x
bad "--threads 0: must be an integer in 1..1024" --tasks 2 --threads 0
bad "--time 1:2: must be \\[D-\\]HH:MM:SS" --tasks 2 --time 1:2
bad "--time 00:61:00: must be" --tasks 2 --time 00:61:00
bad "--time 00:02:00: must be more than 00:03:00" --tasks 2 --time 00:02:00
bad "--partition a b: must be a partition name" --tasks 2 --partition "a b"
bad "unknown option --nodes" --tasks 2 --nodes 3
"$G" slurm --db missing.db --tasks 2 >/dev/null 2>missing.err
check_eq "a database that does not exist: exit 3" "$?" 3
check "and none is created" test ! -e missing.db

"$G" enqueue --db s.db "${JOB[@]}" >/dev/null 2>&1
"$G" slurm --db s.db --tasks 3 --threads 1 --time 1-02:03:04 --partition short --lease 3 \
  >path.out 2>slurm.err
check_eq "slurm exit status" "$?" 0
S=$PWD/s.sbatch
check_eq "prints the script's path" "$(cat path.out)" "$S"
check "the script is executable" test -x "$S"
check_match "a bash script" "$S" '^#!/bin/bash$'
for l in "--array=0-2" "--ntasks=1" "--cpus-per-task=1" "--time=1-02:03:04" "--partition=short" \
  "--signal=B:USR1@120" "--requeue" "--open-mode=append" "--chdir=$PWD" \
  "--output=$PWD/s.runs/slurm-%A_%a.out"; do
  check_match "#SBATCH $l" "$S" "^#SBATCH $l\$"
done
check_match "each task execs one worker on the same database until it is empty" "$S" \
  "^exec $(realpath "$G") work --db $PWD/s.db --until-empty --threads 1 --lease 3\$"
check_eq "every #SBATCH line has a comment above it or the block's" \
  "$(grep -c '^# ' "$S" | awk '{ print ($1 >= 15) }')" 1
check "bash reads it" bash -n "$S"
"$G" slurm --db s.db --tasks 2 --threads 4 --script other.sh >/dev/null 2>&1
check_match "--threads 4: cpus-per-task 4 and work --threads 4" other.sh "^#SBATCH --cpus-per-task=4\$"
check_match "no --time: the partition's default, said in a comment" other.sh "^# No --time"

# The script as an array task, then USR1 from "Slurm".
SLURM_JOB_ID=41 SLURM_ARRAY_JOB_ID=40 SLURM_ARRAY_TASK_ID=2 SLURM_RESTART_COUNT=1 \
  bash "$S" 2>task.log &
pid=$!
await "the task's worker runs the job and has written 2 sample rows" 1200 \
  eval 'state_is s.db 1 running && [ "$(nrows s.db 1)" -ge 2 ]'
check_eq "the worker id names host, pid, array job 40, task 2, restart 1" \
  "$(q s.db "SELECT worker FROM jobs WHERE id = 1")" "$(hostname):$pid:slurm-40_2.r1"
check_eq "exec: the batch shell is the worker" "$(cat /proc/$pid/comm 2>/dev/null)" grainpress
kill -USR1 $pid
wait $pid
check_eq "USR1: the worker exits 0" "$?" 0
check_match "USR1: checkpointed and released" task.log "job 1: signal 10: checkpointed at step [0-9]+ and released"
check_eq "the job is back in the queue, attempts not counted" \
  "$(q s.db "SELECT state || ' ' || attempts FROM jobs WHERE id = 1")" "queued 0"
cut=$(last_row s.db 1)
SLURM_ARRAY_JOB_ID=40 SLURM_ARRAY_TASK_ID=0 bash "$S" 2>task2.log &
pid=$!
await "the next task runs the job past its last sample row (step $cut)" 3000 rows_past s.db 1 "$cut"
kill -USR1 $pid
wait $pid
check_eq "the next task, stopped the same way: exit 0" "$?" 0
check_match "the next task resumed from that checkpoint" task2.log "job 1: resuming from checkpoint.h5 at step"
check "no duplicate or missing sample rows" samples_complete s.db 1
ref_long ref.db "$(last_row s.db 1)"
check "sample rows equal the uninterrupted run's" same_samples s.db 1 ref.db 1

PATH=/nonexistent "$(realpath "$G")" slurm --db s.db --tasks 1 --script x.sh --submit >/dev/null 2>nosbatch.err
check_eq "--submit without sbatch: exit 1" "$?" 1
check_match "and says so" nosbatch.err "cannot run sbatch: No such file or directory"
check_match "the script is left for later" nosbatch.err "the script is written: sbatch x.sh to try again"
finish
