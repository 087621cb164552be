# lib.sh: shared helpers of the runner's end-to-end tests (sourced, not run).
# Usage in a test: source lib.sh GRAINPRESS SOURCE_DIR NAME.  Gives
#   $G        the grainpress binary,  $SRC the source tree,
#   a fresh scratch directory as the current directory (kept for reading
#   after a failure: <build>/tests/<NAME>.d),
#   check / check_eq / check_match  (count failures; finish prints them),
#   wait_for TRIES CMD...  (poll until CMD succeeds, at most TRIES times),
#   await DESCRIPTION TRIES CMD...  (the same as a check),
#   same_results DB_A ID_A DB_B ID_B  (samples, profiles, summary equal bit
#   for bit, compared in SQL, so no number goes through text),
#   same_samples DB_A ID_A DB_B ID_B  (the same for two runs of a LONG job
#   stopped at different steps: the sample rows of the steps both reached),
#   finish (exit 1 when a check failed).
set -u
G=$(realpath "$1")
SRC=$(realpath "$2")
NAME=$3
FAILS=0
if [ ! -x "$G" ]; then
  printf '%s: grainpress binary %s not found\n' "$NAME" "$1"
  exit 1
fi
rm -rf "$NAME.d"
mkdir -p "$NAME.d"
cd "$NAME.d" || exit 1

# However the test ends, no worker it started in the background is left
# running (a LONG job would go on for minutes); then the test's own
# clean-ups, in the order given to on_exit.
EXIT_HOOKS=()
on_exit() { EXIT_HOOKS+=("$*"); } # CMD...: run at exit
lib_exit() {
  local p h
  for p in $(jobs -p); do kill -KILL "$p" 2>/dev/null; done
  for h in "${EXIT_HOOKS[@]}"; do eval "$h"; done
}
trap lib_exit EXIT

# Small, fast jobs (D = 2 at W = 4 holds about 90 grains; I = 0.3 makes the
# piston fast, so a job is ~1e5 steps, a few seconds).
SMALL=(--set D=2 --set W=4 --set phi0=0.4 --set I=0.3 --set t_settle=1)
# A job no test waits out: the same grains and box (X follows s_max), the
# piston 1500 times slower, so s_max = 4 is ~7e7 steps (several minutes of
# the fastest core, hours under the sanitizers), sampled every ~3.6e3 steps.
# A test that signals, kills, cancels or starves a job runs this one, waits
# for the state it needs (running, a checkpoint on disk, sample rows), acts,
# and stops the job itself: the job is always mid-run when the test acts,
# however fast or loaded the machine.  Its results are compared with
# same_samples, against a reference run stopped the same way (ref_long).
LONG=(--set D=2 --set W=4 --set phi0=0.4 --set I=0.0002 --set t_settle=1 --set s_max=4
      --set sample_ds=0.0002)

say() { printf '%s\n' "$*"; }

check() { # DESCRIPTION CMD...
  local what=$1
  shift
  if "$@"; then
    say "ok   $what"
  else
    say "FAIL $what"
    FAILS=$((FAILS + 1))
  fi
}

check_eq() { # DESCRIPTION ACTUAL EXPECTED
  if [ "$2" = "$3" ]; then
    say "ok   $1"
  else
    say "FAIL $1: got '$2', expected '$3'"
    FAILS=$((FAILS + 1))
  fi
}

check_match() { # DESCRIPTION FILE REGEX (grep -E)
  if grep -Eq -- "$3" "$2"; then
    say "ok   $1"
  else
    say "FAIL $1: no /$3/ in $2:"
    sed 's/^/     | /' "$2" | head -20
    FAILS=$((FAILS + 1))
  fi
}

# Polls for a state: CMD is tried at most TRIES times, 0.1 s apart (so
# TRIES / 10 seconds on an idle machine, longer on a loaded one, where each
# try takes longer too).  The pause is not the synchronisation: the state
# is; TRIES only bounds how long a test waits for a state that never comes.
wait_for() { # TRIES CMD...: 0 once CMD succeeds, 1 when it never did
  local n=$1
  shift
  while [ "$n" -gt 1 ]; do
    if "$@"; then return 0; fi
    sleep 0.1
    n=$((n - 1))
  done
  "$@"
}
await() { # DESCRIPTION TRIES CMD...: wait_for as a check
  local what=$1 n=$2
  shift 2
  if wait_for "$n" "$@"; then
    say "ok   $what"
  else
    say "FAIL $what (not reached in $n tries)"
    FAILS=$((FAILS + 1))
    return 1
  fi
}

q() { sqlite3 -batch -cmd ".timeout 10000" "$@"; } # DB SQL

state_is() { [ "$(q "$1" "SELECT state FROM jobs WHERE id = $2")" = "$3" ]; }
# Sample rows the job has in the database, and the step of its last one (0 if none).
nrows() { q "$1" "SELECT count(*) FROM sample_data WHERE job_id = $2"; }
last_row() { q "$1" "SELECT coalesce(max(step), 0) FROM sample_data WHERE job_id = $2"; }
rows_past() { [ "$(last_row "$1" "$2")" -gt "$3" ]; } # DB ID STEP
# Running, with a checkpoint file on disk and at least N sample rows.
running_with() { # DB ID CHECKPOINT N
  state_is "$1" "$2" running && [ -s "$3" ] && [ "$(nrows "$1" "$2")" -ge "$4" ]
}
lease_over() { # DB ID: the job has no lease, or it has run out
  [ "$(q "$1" "SELECT coalesce(lease_expires, 0) < (julianday('now') - 2440587.5) * 86400.0
               FROM jobs WHERE id = $2")" = 1 ]
}

# "a.c IS NOT b.c OR ..." over the columns of table except those named.
diff_expr() { # DB TABLE EXCLUDED...
  local db=$1 tab=$2
  shift 2
  local ex="'job_id'" c
  for c in "$@"; do ex="$ex, '$c'"; done
  q "$db" "SELECT group_concat('a.\"' || name || '\" IS NOT b.\"' || name || '\"', ' OR ')
           FROM pragma_table_info('$tab') WHERE name NOT IN ($ex)"
}

same_results() { # DB_A ID_A DB_B ID_B: prints what differs, 0 when nothing does
  local A=$1 ia=$2 B=$3 ib=$4 bad=0 t keys on na nb nj nd
  for t in sample_data:step profile_data:step,k summaries:; do
    keys=${t#*:}
    t=${t%%:*}
    on="1"
    for k in ${keys//,/ }; do on="$on AND a.$k = b.$k"; done
    na=$(q "$A" "SELECT count(*) FROM $t WHERE job_id = $ia")
    nb=$(q "$B" "SELECT count(*) FROM $t WHERE job_id = $ib")
    nj=$(q "$A" "ATTACH '$B' AS o; SELECT count(*) FROM main.$t a JOIN o.$t b ON $on
                 WHERE a.job_id = $ia AND b.job_id = $ib")
    nd=$(q "$A" "ATTACH '$B' AS o; SELECT count(*) FROM main.$t a JOIN o.$t b ON $on
                 WHERE a.job_id = $ia AND b.job_id = $ib AND ($(diff_expr "$A" "$t"))")
    if [ "$na" != "$nb" ] || [ "$nj" != "$na" ] || [ "$nd" != 0 ] || [ "$na" = 0 ]; then
      say "     $t: $na rows vs $nb, $nj matched by key, $nd differ"
      bad=1
    fi
  done
  return $bad
}

# The sample rows of the steps both runs of a LONG job reached (the lesser
# last step), equal bit for bit and as many; prints what differs and the
# rows compared.  The profiles and the summary are written when a job ends,
# which a LONG job never does in a test.
same_samples() { # DB_A ID_A DB_B ID_B
  local A=$1 ia=$2 B=$3 ib=$4 upto n na nb nd
  upto=$(last_row "$A" "$ia")
  n=$(last_row "$B" "$ib")
  [ "$n" -lt "$upto" ] && upto=$n
  na=$(q "$A" "SELECT count(*) FROM sample_data WHERE job_id = $ia AND step <= $upto")
  nb=$(q "$B" "SELECT count(*) FROM sample_data WHERE job_id = $ib AND step <= $upto")
  nd=$(q "$A" "ATTACH '$B' AS o; SELECT count(*) FROM main.sample_data a JOIN o.sample_data b
               ON a.step = b.step WHERE a.job_id = $ia AND b.job_id = $ib AND a.step <= $upto
               AND NOT ($(diff_expr "$A" sample_data))")
  say "     $na sample rows to step $upto compared"
  if [ "$na" != "$nb" ] || [ "$nd" != "$na" ] || [ "$na" -lt 2 ]; then
    say "     sample_data: $na rows vs $nb, $nd equal"
    return 1
  fi
}

# Run the LONG job (with the extra --set arguments) in DB from the start,
# uninterrupted, until it has sample rows past STEP; then stop it (SIGTERM).
# The reference of same_samples.
ref_long() { # DB STEP [--set ...]
  local db=$1 step=$2 pid
  shift 2
  "$G" enqueue --db "$db" "${LONG[@]}" "$@" >/dev/null 2>&1
  "$G" work --db "$db" --until-empty --lease 1.5 2>"$db.log" &
  pid=$!
  await "reference: sample rows past step $step" 6000 rows_past "$db" 1 "$step"
  kill -TERM $pid
  wait $pid
  check_eq "reference: stopped by the test (exit 0), not ended" \
    "$?|$(q "$db" "SELECT state FROM jobs WHERE id = 1")" "0|queued"
}

# No (job, step) twice and sample indices 0..n-1 without a gap.
samples_complete() { # DB ID
  [ "$(q "$1" "SELECT count(*) = count(DISTINCT step) AND count(*) = max(idx) + 1
                AND min(idx) = 0 AND count(*) = count(DISTINCT idx)
                FROM sample_data WHERE job_id = $2")" = 1 ]
}

finish() {
  if [ "$FAILS" -ne 0 ]; then
    say "$NAME: $FAILS check(s) failed (files in $PWD)"
    exit 1
  fi
  say "$NAME: all checks passed"
  exit 0
}
