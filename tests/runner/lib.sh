# lib.sh: shared helpers of the runner's end-to-end tests (sourced, not run).
# Usage in a test: source lib.sh GRAINPRESS SOURCE_DIR NAME.  Gives
#   $G        the grainpress binary,  $SRC the source tree,
#   a fresh scratch directory as the current directory (kept for reading
#   after a failure: <build>/tests/<NAME>.d),
#   check / check_eq / check_match  (count failures; finish prints them),
#   wait_for SECONDS CMD...  (poll until CMD succeeds),
#   same_results DB_A ID_A DB_B ID_B  (samples, profiles, summary equal bit
#   for bit, compared in SQL, so no number goes through text),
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

# Small, fast jobs (D = 2 at W = 4 holds about 90 grains; I = 0.3 makes the
# piston fast, so a job is ~1e5 steps, a few seconds).
SMALL=(--set D=2 --set W=4 --set phi0=0.4 --set I=0.3 --set t_settle=1)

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

wait_for() { # SECONDS CMD...: 0 once CMD succeeds, 1 on timeout
  local end=$((SECONDS + $1))
  shift
  while [ $SECONDS -lt $end ]; do
    if "$@"; then return 0; fi
    sleep 0.1
  done
  "$@"
}

q() { sqlite3 -batch -cmd ".timeout 10000" "$@"; } # DB SQL

# Piston travel the job's worker has reported (-1 before the first heartbeat).
progress_s() { q "$1" "SELECT coalesce(progress_s, -1) FROM jobs WHERE id = $2"; }
past_s() { awk -v a="$(progress_s "$1" "$2")" -v b="$3" 'BEGIN { exit !(a > b) }'; }
state_is() { [ "$(q "$1" "SELECT state FROM jobs WHERE id = $2")" = "$3" ]; }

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
