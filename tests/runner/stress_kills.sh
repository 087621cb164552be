# stress_kills.sh KILLS: random SIGKILLs across a whole sweep lose nothing.
# A sweep of 10 small jobs (s_max 3, or 7 for more than 10 kills), 3 worker
# processes; a driver sends SIGKILL to a random worker at random moments
# (0.05 to 0.6 s apart, so kills land during claims, fills, samples,
# checkpoint writes -- every chunk is checkpointed -- and final summaries)
# until KILLS kills were sent, restarting each killed worker at once.  The
# sweep is there for every kill: whenever all its jobs are done before
# KILLS kills were sent (a fast machine), the driver adds 10 more (the next
# seeds) and goes on.  Afterwards, against an uninterrupted run of the same
# jobs (its own database):
#   - every job done, finished exactly once;
#   - no duplicate or missing sample rows, profiles present;
#   - every job's samples, profiles and summary bitwise equal (in SQL);
#   - the kills were real: KILLS workers died of SIGKILL.
# ctest runs it with 10 kills (runner_stress_kills, CI) and with 100
# (runner_stress_kills_100, label stress, not in CI presets).
source "$(dirname "$0")/lib.sh" "$1" "$2" "runner_stress_kills_${3:-10}"
KILLS=${3:-10}
NJ=10
W=3
LEASE=1
# longer jobs for more kills, so that one sweep mostly outlasts them
SMAX=$((KILLS > 10 ? 7 : 3))
JOB=("${SMALL[@]}" --set s_max=$SMAX)
RANDOM=${GP_STRESS_SEED:-12345} # the driver's choices are repeatable
say "note: $KILLS kills, driver seed ${GP_STRESS_SEED:-12345}"

NJOBS=0
add_jobs() { # DB: the next NJ seeds
  "$G" enqueue --db "$1" "${JOB[@]}" --set seed="$(seq -s, $((NJOBS + 1)) $((NJOBS + NJ)))" \
    >/dev/null 2>&1
  NJOBS=$((NJOBS + NJ))
  # far more attempts than kills: a job killed often must not be given up
  q "$1" "UPDATE jobs SET max_attempts = 100000"
}
add_jobs k.db
declare -a pid
start() { # SLOT: a polling worker (no --until-empty: a killed worker's job is
  # leased until its lease runs out, and someone must be there to take it)
  "$G" work --db k.db --lease $LEASE --checkpoint-every 0 2>>"w$1.log" &
  pid[$1]=$!
}
all_done() { [ "$(q k.db "SELECT count(*) FROM jobs WHERE state = 'done'")" = $NJOBS ]; }
for s in $(seq 0 $((W - 1))); do start "$s"; done
kills=0 sigkilled=0 other=0 added=0 t0=$SECONDS
while [ $kills -lt "$KILLS" ]; do
  if all_done; then
    add_jobs k.db
    added=$((added + 1))
  fi
  sleep "$(printf '0.%02d' $((5 + RANDOM % 56)))"
  s=$((RANDOM % W))
  kill -9 "${pid[$s]}" 2>/dev/null
  wait "${pid[$s]}" 2>/dev/null
  rc=$?
  if [ $rc = 137 ]; then sigkilled=$((sigkilled + 1)); else other=$((other + 1)); fi
  kills=$((kills + 1))
  start "$s"
done
say "note: $kills kills sent in $((SECONDS - t0)) s ($sigkilled died of SIGKILL, $other had exited)"
say "note: $NJOBS jobs ($added time(s) $NJ more, the sweep having ended before the kills)"
check "workers died of SIGKILL ($sigkilled of $kills; the rest had exited: $other)" \
  test $sigkilled -ge $((KILLS * 9 / 10))
await "every job done after the kills" 3000 all_done
t1=$SECONDS
for s in $(seq 0 $((W - 1))); do kill -TERM "${pid[$s]}" 2>/dev/null; done
for s in $(seq 0 $((W - 1))); do wait "${pid[$s]}" 2>/dev/null; done
check_eq "every job done ($((t1 - t0)) s after the first worker)" \
  "$(q k.db "SELECT count(*) FROM jobs WHERE state = 'done'")" $NJOBS
check_eq "each job finished exactly once" \
  "$(q k.db "SELECT count(*) FROM jobs j WHERE (SELECT count(*) FROM events e
              WHERE e.job_id = j.id AND e.event = 'finished') = 1")" $NJOBS

# The reference: the same jobs, uninterrupted.
NK=$NJOBS NJOBS=0
while [ $NJOBS -lt $NK ]; do add_jobs ref.db; done
t0=$SECONDS
"$G" work --db ref.db --jobs 2 --until-empty 2>ref.log
check_eq "reference sweep: $NJOBS jobs done ($((SECONDS - t0)) s)" \
  "$(q ref.db "SELECT count(*) FROM jobs WHERE state = 'done'")" $NJOBS
say "note: claims $(q k.db "SELECT count(*) FROM events WHERE event = 'claimed'"), take-overs \
$(q k.db "SELECT count(*) FROM events WHERE event = 'taken_over'"), resumed from .prev \
$(q k.db "SELECT count(*) FROM events WHERE event = 'resumed_prev'")"
check_eq "no job failed" "$(q k.db "SELECT count(*) FROM events WHERE event IN ('failed', 'gave_up')")" 0
bad=0 diff=0
for id in $(seq 1 $NJOBS); do
  samples_complete k.db "$id" || bad=$((bad + 1))
  same_results k.db "$id" ref.db "$id" || { diff=$((diff + 1)); say "     (job $id)"; }
done
check_eq "jobs with duplicate or missing sample rows" $bad 0
check_eq "jobs whose samples, profiles or summary differ from the uninterrupted run" $diff 0
check_eq "sample rows in all equal the reference's" \
  "$(q k.db "SELECT count(*) FROM sample_data")" "$(q ref.db "SELECT count(*) FROM sample_data")"
check_eq "profile rows in all equal the reference's" \
  "$(q k.db "SELECT count(*) FROM profile_data")" "$(q ref.db "SELECT count(*) FROM profile_data")"
finish
