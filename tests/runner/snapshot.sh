# snapshot.sh: particle snapshots at chosen piston displacements
# (snapshot_s), end to end through the real worker.
#   1. A tiny job with snapshot_s = "1, 2" leaves j.runs/job-1/snapshots.h5
#      with exactly 2 frames, at the first steps where the piston has
#      travelled 1 and 2, and a snapshots.xmf (valid XML) listing both; its
#      samples, profiles and summary equal, bit for bit, those of the same
#      job without snapshots (taking them changes nothing); the path is in
#      the jobs table and in `grainpress show`.
#   2. Killed by SIGKILL right after appending frame 1 (GP_FAULT=snap-kill:1,
#      before any checkpoint at that step), the job is resumed by another
#      worker from an older checkpoint and replays frame 1's step: the file
#      ends with exactly 2 frames, identical to case 1's, and the results
#      again equal the job without snapshots.
#   2b. The same, with the snapshot file then cut to half: the resuming
#      worker moves it aside (snapshots.h5.refused, event snapshots_refused)
#      and, resuming before frame 1, writes both frames again.
#   3. Bad lists are refused at enqueue (exit 2), naming snapshot_s, the bad
#      entry and the range; the database stays byte-identical.
# Needs h5dump and h5diff (hdf5-tools).
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_snapshot
JOB=(--set D=2 --set W=3 --set phi0=0.4 --set I=0.3 --set t_settle=1 --set s_max=3)
SNAP=(--set "snapshot_s=1, 2")
F=j.runs/job-1/snapshots.h5

# The values of dataset $2 of file $1, one per line (h5dump's text).
values() {
  rm -f vals.txt
  h5dump -y -o vals.txt -d "$2" "$1" >/dev/null 2>&1 || return 1
  { tr -s ', \n' '\n\n\n' <vals.txt; echo; } | sed '/^$/d'
}
frames() { values "$1" /particles/grains/position/step | wc -l; }

# The reference: the same job, no snapshots.
mkdir ref && cd ref || exit 1
"$G" enqueue --db j.db "${JOB[@]}" >/dev/null 2>&1
"$G" work --db j.db --until-empty 2>ref.log
check_eq "reference job done" "$(q j.db "SELECT state FROM jobs WHERE id = 1")" done
check "reference: no snapshot file" test ! -e $F
cd ..

# 1. Uninterrupted, with snapshots.
mkdir plain && cd plain || exit 1
"$G" enqueue --db j.db "${JOB[@]}" "${SNAP[@]}" >/dev/null 2>&1
check_eq "snapshot_s stored as given" "$(q j.db "SELECT snapshot_s FROM jobs WHERE id = 1")" "1, 2"
check_eq "same hash as the job without snapshots" \
  "$(q j.db "SELECT hash FROM jobs WHERE id = 1")" "$(q ../ref/j.db "SELECT hash FROM jobs WHERE id = 1")"
"$G" work --db j.db --until-empty 2>plain.log
check_eq "job done" "$(q j.db "SELECT state FROM jobs WHERE id = 1")" done
check "snapshots.h5 written" test -s $F
check "snapshots.xmf written" test -s j.runs/job-1/snapshots.xmf
check_eq "2 frames" "$(frames $F)" 2
check_eq "2 piston positions" "$(values $F /observables/piston_position/value | wc -l)" 2
check_eq "velocity has 2 frames too" "$(values $F /particles/grains/velocity/step | wc -l)" 2
# step k: the first step with the piston at s_k (from the log line of each)
steps=$(values $F /particles/grains/position/step | tr '\n' ' ')
logged=$(sed -n 's/.*snapshot s = [0-9.]* (step \([0-9]*\),.*/\1/p' plain.log | tr '\n' ' ')
check_eq "frame steps as logged" "$steps" "$logged"
check "piston at 1 and 2 (within one step of travel)" awk -v v="$(values $F /observables/piston_position/value | tr '\n' ' ')" \
  'BEGIN { split(v, a, " "); exit !(a[1] >= 1 && a[1] < 1.001 && a[2] >= 2 && a[2] < 2.001) }'
check_eq "the .xmf lists 2 frames" "$(grep -c '<Grid Name="frame_' j.runs/job-1/snapshots.xmf)" 2
check_match "the .xmf points into snapshots.h5" j.runs/job-1/snapshots.xmf \
  'snapshots.h5:/particles/grains/position/value'
if command -v xmllint >/dev/null; then
  check "the .xmf is well-formed XML" xmllint --noout j.runs/job-1/snapshots.xmf
fi
check "no temporary file left" test ! -e $F.tmp
check_eq "jobs.snapshots is the file" "$(q j.db "SELECT snapshots FROM jobs WHERE id = 1")" "$PWD/$F"
check_eq "one snapshot event per frame" \
  "$(q j.db "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'snapshot'")" 2
"$G" show --db j.db 1 >show.txt 2>&1
check_match "show names the snapshot file" show.txt "$PWD/$F"
check_match "show lists snapshot_s" show.txt "snapshot_s +1, 2"
check "samples, profiles and summary equal the job without snapshots" \
  same_results j.db 1 ../ref/j.db 1
cd ..

# 2. Killed right after frame 1, resumed from an older checkpoint.
mkdir killed && cd killed || exit 1
"$G" enqueue --db j.db "${JOB[@]}" "${SNAP[@]}" >/dev/null 2>&1
GP_FAULT=snap-kill:1 "$G" work --db j.db --until-empty --lease 2 --checkpoint-every 0 2>a.log &
a=$!
{ wait $a; } 2>/dev/null
check_eq "worker A died of SIGKILL" "$?" 137
check_eq "A left 1 frame" "$(frames $F)" 1
ck_step=$(h5dump -a /grainpress/state/step j.runs/job-1/checkpoint.h5 2>/dev/null |
  sed -n 's/^ *(0): *\([0-9]*\).*/\1/p')
f1=$(values $F /particles/grains/position/step | head -1)
check "A's newest checkpoint (step $ck_step) is before frame 1 (step $f1)" \
  test -n "$ck_step" -a "${ck_step:-0}" -lt "${f1:-0}"
await "A's lease has run out" 300 lease_over j.db 1
"$G" work --db j.db --until-empty 2>b.log
check_eq "job done after the take-over" "$(q j.db "SELECT state FROM jobs WHERE id = 1")" done
check_match "B resumed from the checkpoint" b.log "job 1: resuming from checkpoint.h5 at step $ck_step"
check_eq "exactly 2 frames after the replay" "$(frames $F)" 2
check_eq "B appended frame 2 only" "$(grep -c 'snapshot s = ' b.log)" 1
for d in position/value position/step position/time velocity/value; do
  check "frames equal the uninterrupted run's ($d)" \
    h5diff -q $F ../plain/$F /particles/grains/$d
done
check "piston positions equal" h5diff -q $F ../plain/$F /observables/piston_position/value
check_eq "the .xmf lists 2 frames" "$(grep -c '<Grid Name="frame_' j.runs/job-1/snapshots.xmf)" 2
check "no duplicate or missing sample rows" samples_complete j.db 1
check "samples, profiles and summary equal the job without snapshots" \
  same_results j.db 1 ../ref/j.db 1
check_eq "no snapshot missed" \
  "$(q j.db "SELECT count(*) FROM events WHERE job_id = 1 AND event LIKE 'snapshot%missed'")" 0
cd ..

# 2b. Killed the same way, then the snapshot file damaged.
mkdir damaged && cd damaged || exit 1
"$G" enqueue --db j.db "${JOB[@]}" "${SNAP[@]}" >/dev/null 2>&1
GP_FAULT=snap-kill:1 "$G" work --db j.db --until-empty --lease 2 --checkpoint-every 0 2>a.log &
a=$!
{ wait $a; } 2>/dev/null
check_eq "damaged: worker A died of SIGKILL" "$?" 137
size=$(stat -c %s $F)
truncate -s $((size / 2)) $F
await "damaged: A's lease has run out" 300 lease_over j.db 1
"$G" work --db j.db --until-empty 2>b.log
check_eq "damaged: job done" "$(q j.db "SELECT state FROM jobs WHERE id = 1")" done
check "damaged: the cut file moved aside" test -e $F.refused
check_eq "damaged: event snapshots_refused" \
  "$(q j.db "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'snapshots_refused'")" 1
check_eq "damaged: 2 frames in the new file" "$(frames $F)" 2
check "damaged: frames equal the uninterrupted run's" \
  h5diff -q $F ../plain/$F /particles/grains/position/value
check "damaged: samples, profiles and summary equal the job without snapshots" \
  same_results j.db 1 ../ref/j.db 1
cd ..

# 3. Bad lists refused at enqueue, database untouched.
"$G" enqueue --db e.db "${JOB[@]}" >/dev/null 2>&1
cp e.db e.before
bad() { # NAME MESSAGE-REGEX ARGS...
  local name=$1 re=$2
  shift 2
  "$G" enqueue --db e.db "$@" >"bad_$name.out" 2>"bad_$name.err"
  check_eq "$name: exit status 2" "$?" 2
  check_match "$name: message" "bad_$name.err" "$re"
  check "$name: database byte-identical" cmp -s e.db e.before
}
bad range 'snapshot_s = "1, 5": 5 is outside \(0, s_max = 3\]' "${JOB[@]}" --set "snapshot_s=1, 5"
bad zero 'snapshot_s = "0": 0 is outside \(0, s_max = 3\]' "${JOB[@]}" --set "snapshot_s=0"
bad order 'snapshot_s = "2, 1": 1 after 2, they must increase' "${JOB[@]}" --set "snapshot_s=2, 1"
bad number 'snapshot_s = "1, x": "x" is not a number' "${JOB[@]}" --set "snapshot_s=1, x"
printf '[job]\nD = 2\nW = 3\nphi0 = 0.4\nsnapshot_s = 0.5, 4\ns_max = 3\n' >bad.ini
bad file 'bad.ini line 5: .*snapshot_s = "0.5, 4": 4 is outside \(0, s_max = 3\]' bad.ini
long=$(printf '%0600d' 1)
bad long 'snapshot_s = .*longer than 511 characters' "${JOB[@]}" --set "snapshot_s=$long"
finish
