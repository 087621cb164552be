# bench_resume.sh: a `grainpress bench` killed while it makes its cached
# states goes on from the partial state it saved, and ends in the bits of a
# bench never stopped.  Killed (SIGKILL) once while settling, once while
# pushing the piston, then run to its end; each kill waits for the state it
# needs (a partial file on disk), never for a time.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_bench_resume
BED=(--W 5 --X 30 --settle-time 2 --I 1 --travel 10 --steps 20)
"$G" bench "${BED[@]}" --no-cache >ref.out 2>ref.err
check_eq "the bench never stopped" "$?" 0
ref=$(sed -n 's/^state_hash: //p' ref.out)
check "gives a state hash" [ -n "$ref" ]

partial() { compgen -G "c/bench-$1-*.partial.h5" >/dev/null; } # KIND
final() { compgen -G "c/bench-$1-*[0-9a-f].h5" >/dev/null; }   # KIND
# run_until NAME KIND: a bench in the background, killed once KIND's partial
# state is on disk
run_until() {
  "$G" bench "${BED[@]}" --cache c --save-every 200 >"$1.out" 2>"$1.err" &
  local pid=$!
  await "$1: a partial $2 state saved" 3000 partial "$2"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  check "$1: killed before its end" [ ! -s "$1.out" ]
}

run_until r1 settled
check "r1: no settled state yet" bash -c "! compgen -G 'c/bench-settled-*[0-9a-f].h5'"
run_until r2 travel
check_match "r2 settled on" r2.err \
  "settling: [0-9]+% \(step [0-9]+ of 40000\)"
check "r2's first progress line is past the first chunk" \
  bash -c "! grep -m1 'settling:' r2.err | grep -q '(step 200 of'"
check "r2 cached the settled state" final settled
check "and removed its partial state" bash -c "! compgen -G 'c/bench-settled-*.partial*'"

"$G" bench "${BED[@]}" --cache c --save-every 200 >r3.out 2>r3.err
check_eq "r3 runs to its end" "$?" 0
check_match "from the settled state and r2's partial travel" r3.out \
  "^settle: settled earlier; travel 10 in 17889 steps \(from the partial state at step [0-9]+\)"
check_eq "in the bits of the bench never stopped" "$(sed -n 's/^state_hash: //p' r3.out)" "$ref"
check "the travel cached" final travel
check "no partial state left" bash -c "! compgen -G 'c/*partial*'"
"$G" bench "${BED[@]}" --cache c >r4.out 2>r4.err
check_match "the next bench loads the cached state" r4.out "^settle: loaded c/bench-travel-"
check_eq "the same bits" "$(sed -n 's/^state_hash: //p' r4.out)" "$ref"
finish
