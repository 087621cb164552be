# slurm_lib.sh: a throw-away single-host Slurm for tests/runner/slurm.sh
# (sourced, not run).  munged, slurmctld and slurmd are started by the test
# itself, as root, with their key, state, spool, logs and sockets under
# $PWD/slurm, inside the private network namespace slurm.sh runs in (only
# loopback exists there, so nothing listens or talks anywhere else), and
# stopped by slurm_down (the test's EXIT trap).
#   slurm_skip REASON   print "SKIPPED: REASON" and exit 77 (ctest SKIP)
#   slurm_up            start the three daemons; SKIP with the reason and
#                       the daemon's log when one does not come up
#   slurm_wait_gone ID SECONDS   until squeue no longer lists job ID
#   slurm_down          cancel what is left, stop the daemons
SLURM_PIDS=()

slurm_skip() {
  printf 'SKIPPED: %s\n' "$*"
  exit 77
}

slurm_down() {
  [ -n "${WATCHDOG:-}" ] && kill "$WATCHDOG" 2>/dev/null
  WATCHDOG=
  if [ -n "${SLURM_CONF:-}" ] && [ -e "$SLURM_CONF" ]; then
    scancel --quiet --user=root 2>/dev/null
    local end=$((SECONDS + 20))
    while [ $SECONDS -lt $end ] && [ -n "$(squeue -h -o %i 2>/dev/null)" ]; do sleep 0.5; done
  fi
  local p
  for p in "${SLURM_PIDS[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${SLURM_PIDS[@]}"; do wait "$p" 2>/dev/null; done
  SLURM_PIDS=()
}

# Show the last lines of a daemon's log (why it did not come up).
slurm_log_tail() { # FILE
  [ -s "$1" ] && sed 's/^/     | /' "$1" | tail -15
}

slurm_up() {
  local S=$PWD/slurm host i
  mkdir -p "$S/state" "$S/spool" "$S/log" "$S/munge" || slurm_skip "cannot create $S"
  chmod 700 "$S/munge"
  # munge: a key made here, its own socket (never the system's /run/munge).
  mungekey --create --keyfile="$S/munge/munge.key" >"$S/log/mungekey.out" 2>&1 ||
    dd if=/dev/urandom of="$S/munge/munge.key" bs=1024 count=1 status=none ||
    slurm_skip "cannot make a munge key"
  chmod 400 "$S/munge/munge.key"
  MUNGE_SOCKET=$S/munge/munge.socket
  munged --force --foreground --key-file="$S/munge/munge.key" --socket="$MUNGE_SOCKET" \
    --pid-file="$S/munge/munged.pid" --log-file="$S/log/munged.log" \
    --seed-file="$S/munge/munged.seed" >"$S/log/munged.out" 2>&1 &
  SLURM_PIDS+=($!)
  for i in $(seq 50); do [ -S "$MUNGE_SOCKET" ] && break; sleep 0.1; done
  if ! munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
    slurm_log_tail "$S/log/munged.log"
    slurm_log_tail "$S/log/munged.out"
    slurm_skip "munged did not start (no credential round trip on $MUNGE_SOCKET)"
  fi
  host=$(hostname -s)
  # Ports: the namespace is private, so no other Slurm can hold them; still
  # one pair per run, away from the standard 6817/6818.
  local p1=$((20000 + ($$ % 20000) * 2)) p2
  p2=$((p1 + 1))
  SLURM_CONF=$S/slurm.conf
  export SLURM_CONF
  cat >"$SLURM_CONF" <<EOC
# A single-host Slurm for grainpress's tests: everything on 127.0.0.1, as root.
ClusterName=grainpress-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$p1
SlurmdPort=$p2
CommunicationParameters=NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=10
MinJobAge=600
SlurmdParameters=config_overrides
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOC
  slurmctld -D -i -f "$SLURM_CONF" >"$S/log/slurmctld.out" 2>&1 &
  SLURM_PIDS+=($!)
  slurmd -D -f "$SLURM_CONF" -N "$host" >"$S/log/slurmd.out" 2>&1 &
  SLURM_PIDS+=($!)
  local st=
  for i in $(seq 60); do
    st=$(sinfo -h -o %T 2>/dev/null)
    [ "$st" = idle ] && break
    sleep 0.5
  done
  if [ "$st" != idle ]; then
    slurm_log_tail "$S/log/slurmctld.log"
    slurm_log_tail "$S/log/slurmd.log"
    slurm_skip "slurmctld/slurmd did not bring node $host up within 30 s (sinfo: '${st:-no answer}')"
  fi
}

slurm_wait_gone() { # JOB_ID SECONDS: 0 once squeue no longer lists the job
  local end=$((SECONDS + $2))
  while [ $SECONDS -lt $end ]; do
    [ -z "$(squeue -h -j "$1" -o %i 2>/dev/null)" ] && return 0
    sleep 1
  done
  return 1
}
