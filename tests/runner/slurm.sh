# slurm.sh: grainpress on a real Slurm, a single host started by this test
# (Debian's slurmctld, slurmd and munge; tests/runner/slurm_lib.sh).
#  1. the smoke sweep (jobs/smoke.ini) submitted as a 2-task array by
#     `grainpress slurm --tasks 2 --submit`: every job done exactly once,
#     samples, profiles and summaries equal (in SQL, bit for bit) to a
#     local `grainpress work` run of the same jobs;
#  2. two LONG jobs (tests/runner/lib.sh) as a 2-task array, one task
#     cancelled with scancel once both jobs run and have written sample
#     rows (so always mid-job): its worker checkpoints and gives the job
#     back (SIGTERM); a resubmission resumes it from that checkpoint (the
#     other task is still busy with its own LONG job); once the job is past
#     the step of the signal the test cancels the arrays; the sample rows
#     of both jobs equal those of uninterrupted runs;
#  3. the task-file pattern (the database taken for NFS): jobs assigned to
#     one file per array task at submit time, ingested after the array,
#     equal to the local run.
# Needs root, the Slurm and munge packages and a private network namespace
# (unshare -n); without them the test says SKIPPED and why (exit 77), and
# never passes without running.  About 2.5 minutes on 2 cores with other
# work on them (the physics: the smoke sweep twice, two small jobs, two
# LONG jobs for a while); its own deadline is 450 s.
if [ -z "${GP_SLURM_NETNS:-}" ]; then
  skip() { printf 'SKIPPED: %s\n' "$*"; exit 77; }
  [ "$(id -u)" = 0 ] || skip "not root: the test starts munged, slurmctld and slurmd itself"
  for c in munged mungekey munge unmunge slurmctld slurmd sbatch squeue sinfo scancel unshare ip; do
    command -v "$c" >/dev/null ||
      skip "$c not found (apt-get install slurmctld slurmd slurm-client munge iproute2)"
  done
  unshare --net true 2>/dev/null || skip "cannot make a private network namespace (unshare --net)"
  # Everything Slurm opens stays in a network namespace of its own, whose
  # only interface is loopback.
  exec unshare --net -- env GP_SLURM_NETNS=1 bash "$0" "$@"
fi
# glibc's getaddrinfo(AI_ADDRCONFIG), which Slurm uses, finds no address
# when the only IPv4 address is 127.0.0.1: give lo a second one (of this
# namespace only, reachable from nowhere).
ip link set lo up && ip addr add 10.254.254.254/32 dev lo || {
  printf 'SKIPPED: cannot bring up loopback in the private network namespace\n'
  exit 77
}
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_slurm
source "$SRC/tests/runner/slurm_lib.sh"
T0=$SECONDS
# Stop the daemons however the test ends: a failure, a signal, or its own
# deadline (before ctest's TIMEOUT, whose kill would leave them running).
trap slurm_down EXIT
trap 'say "FAIL interrupted (signal) at $((SECONDS - T0)) s"; exit 1' TERM INT
# (Its own output to /dev/null and its sleep killed with it: ctest waits for
# every process that holds the test's output.)
(
  exec >/dev/null 2>&1
  trap 'kill $nap; exit 0' TERM
  sleep 450 &
  nap=$!
  wait $nap && kill -TERM $$
) &
WATCHDOG=$!
host=$(hostname -s)
getent hosts "$host" | grep -q '^127\.' ||
  slurm_skip "host name $host does not resolve to a loopback address (slurm.conf needs it)"
slurm_up
say "ok   Slurm up: munged, slurmctld, slurmd on $host, 127.0.0.1 ($((SECONDS - T0)) s)"

# The reference: the same jobs run here, two local workers.
mkdir ref && (cd ref && "$G" enqueue --db ref.db "$SRC/jobs/smoke.ini" >/dev/null 2>&1 &&
  "$G" enqueue --db ref.db "${SMALL[@]}" --set s_max=3 --set seed=7,8 >/dev/null 2>&1 &&
  "$G" work --db ref.db --jobs 2 --until-empty 2>ref.log)
check_eq "reference: 4 jobs done locally" "$(q ref/ref.db "SELECT count(*) FROM jobs WHERE state = 'done'")" 4

# ---- 1. the smoke sweep as a 2-task array --------------------------------
mkdir a && cd a || exit 1
"$G" enqueue --db a.db "$SRC/jobs/smoke.ini" >/dev/null 2>&1
"$G" slurm --db a.db --tasks 2 --time 00:10:00 --partition test --submit >id.out 2>slurm.err
check_eq "slurm --submit exit status" "$?" 0
A=$(cat id.out)
check_match "it printed the Slurm job id" id.out '^[0-9]+$'
check_match "the script is an array of 2 tasks" a.sbatch '^#SBATCH --array=0-1$'
check "the array finished within 150 s" slurm_wait_gone "$A" 150
check_eq "every job done" "$(q a.db "SELECT group_concat(state) FROM jobs")" "done,done"
check_eq "each job claimed once and finished once, no take-over, no release" \
  "$(q a.db "SELECT group_concat(n, ',') FROM (SELECT job_id, sum(event = 'claimed') || '/' ||
     sum(event = 'finished') || '/' || sum(event IN ('taken_over', 'released')) AS n
     FROM events GROUP BY job_id ORDER BY job_id)")" "1/1/0,1/1/0"
# host:pid:slurm-<array job>_<task>.r<restarts>
tasks_of() { # DB ARRAY_JOB EVENT: "task0 task1" from the worker ids of EVENT
  q "$1" "SELECT DISTINCT worker FROM events WHERE event = '$3'" |
    sed -E "s/^$(hostname):[0-9]+:slurm-$2_([0-9]+)\.r0\$/task\1/" | sort | tr '\n' ' '
}
check_eq "two array tasks ran them; worker ids name host, pid, array job, task, restarts" \
  "$(tasks_of a.db "$A" claimed)" "task0 task1 "
for id in 1 2; do
  check "job $id: samples, profiles, summary equal to the local run" same_results a.db $id ../ref/ref.db $id
  check "job $id: samples complete" samples_complete a.db $id
done
check "one Slurm log per task" test -s a.runs/slurm-${A}_0.out -a -s a.runs/slurm-${A}_1.out
cd ..
say "     (part 1 done at $((SECONDS - T0)) s)"

# ---- 2. scancel one task mid-job -----------------------------------------
mkdir b && cd b || exit 1
"$G" enqueue --db b.db "$SRC/jobs/smoke.ini" >/dev/null 2>&1 # ids 1, 2 as in ref (not run here)
"$G" cancel --db b.db 1 >/dev/null && "$G" cancel --db b.db 2 >/dev/null
"$G" enqueue --db b.db "${LONG[@]}" --set seed=5,6 >/dev/null 2>&1 # 3, 4
# --lease 3: a heartbeat (with the sample rows the test waits for) every second.
"$G" slurm --db b.db --tasks 2 --time 00:10:00 --lease 3 --submit >id.out 2>slurm.err
B=$(cat id.out)
check_match "second array submitted" id.out '^[0-9]+$'
runs() { state_is b.db "$1" running && [ "$(nrows b.db "$1")" -ge 2 ]; } # ID
await "jobs 3 and 4 run in the array's tasks and have written sample rows" 1800 \
  eval 'runs 3 && runs 4'
victim=$(q b.db "SELECT worker FROM jobs WHERE id = 4" | sed -nE 's/.*:slurm-[0-9]+_([01])\.r[0-9]+$/\1/p')
check_match "job 4 runs in an array task" <(echo "${victim:-none}") '^[01]$'
scancel "${B}_${victim:-0}"
check_eq "scancel exit status" "$?" 0
released() { [ "$(q b.db "SELECT count(*) FROM events WHERE job_id = 4 AND event = 'released'
                          AND detail = 'signal'")" = "$1" ]; }
await "job 4 given back by the cancelled task's worker (SIGTERM: checkpoint, release)" 300 \
  released 1
cut=$(last_row b.db 4)
"$G" slurm --db b.db --tasks 1 --time 00:10:00 --lease 3 --script again.sbatch --submit \
  >id2.out 2>>slurm.err
C=$(cat id2.out)
check_match "a resubmission for it" id2.out '^[0-9]+$'
await "job 4 resumed by the resubmission, sample rows past step $cut" 1800 rows_past b.db 4 "$cut"
scancel "$B" "$C"
check "the arrays ended within 60 s of scancel" eval 'slurm_wait_gone "$B" 60 && slurm_wait_gone "$C" 60'
check_eq "jobs 3 and 4 given back at the scancel, not finished" \
  "$(q b.db "SELECT group_concat(state) FROM jobs WHERE id IN (3, 4)")" "queued,queued"
check_eq "job 4: claimed twice, released twice (each a signal), never finished or taken over" \
  "$(q b.db "SELECT sum(event = 'claimed') || '/' || sum(event = 'released' AND detail = 'signal')
     || '/' || sum(event = 'finished') || '/' || sum(event = 'taken_over') FROM events
     WHERE job_id = 4")" "2/2/0/0"
check_match "job 4 resumed from the checkpoint written at the signal" \
  <(cat b.runs/slurm-*.out 2>/dev/null) "job 4: resuming from checkpoint.h5 at step [0-9]+"
cd ..
for id in 3 4; do
  ref_long ref/long$id.db "$(last_row b/b.db $id)" --set seed=$((id + 2))
  check "job $id: sample rows equal the uninterrupted run's" same_samples b/b.db $id ref/long$id.db 1
  check "job $id: samples complete, no duplicates" samples_complete b/b.db $id
done
say "     (part 2 done at $((SECONDS - T0)) s)"
# ---- 3. the task-file pattern, as on NFS (GP_TEST_FSTYPE reaches the tasks)
mkdir c && cd c || exit 1
"$G" enqueue --db c.db "$SRC/jobs/smoke.ini" "${SMALL[@]}" --set s_max=12 --set seed=5,6 \
  >/dev/null 2>&1 && for id in 1 2 3 4; do "$G" cancel --db c.db $id >/dev/null; done
"$G" enqueue --db c.db "${SMALL[@]}" --set s_max=3 --set seed=7,8 >/dev/null 2>&1 # 5, 6
GP_TEST_FSTYPE=0x6969 "$G" slurm --db c.db --tasks 2 --time 00:10:00 --submit >id.out 2>slurm.err
check_match "on (pretend) NFS: jobs assigned to task files, array submitted" id.out '^[0-9]+$'
check "that array finished within 90 s" slurm_wait_gone "$(cat id.out)" 90
GP_TEST_FSTYPE=0x6969 "$G" ingest --db c.db 2>ingest.err
check_match "ingest loads both" ingest.err "2 file\\(s\\) into c.db: 2 done and 0 failed job\\(s\\) loaded"
for id in 5 6; do
  check "job $id: ingested results equal to the local run" same_results c.db $id ../ref/ref.db $((id - 2))
done
check_eq "the task files' workers were array tasks" "$(tasks_of c.db "$(cat id.out)" claimed)" "task0 task1 "
cd ..
say "     (part 3 done at $((SECONDS - T0)) s)"
slurm_down
trap - EXIT
say "runner_slurm: $((SECONDS - T0)) s"
finish
