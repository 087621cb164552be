#!/bin/sh
# selftest.sh: check_includes.sh can fail.  Two small trees under fixtures/
# laid out as engine/ and runner/ are (the runner in its future rooms):
#   good  every include downward or within a room, no circle: exit 0;
#   bad   an upward include (model -> observe), the runner including an
#         engine-internal header, sideways (jobs -> cluster) and upward
#         (report -> cli) includes in the runner, two headers that include
#         each other, a module circle hidden behind one header (state.h
#         declares force.c's function; state.c calls it, force.c includes
#         state.h), the room circle the upward include makes, and a header
#         that does not exist: each reported, exit 1.  An #include inside a
#         comment or a string, and a function named in a comment, are not
#         imports.
# Then the allow-list: all of bad's violations listed is exit 0; one entry
# more (no longer found) is exit 1 and named stale.
# Usage: selftest.sh SCRATCH_DIR
set -u
here=$(cd "$(dirname "$0")" && pwd)
C="$here/check_includes.sh"
F="$here/fixtures"
name=lint_selftest
out=${1:?usage: selftest.sh SCRATCH_DIR}
. "$here/selftest_lib.sh"

sh "$C" -a /dev/null "$F/good" >"$out/good.out" 2>&1
rc=$?
check "good: exit 0 (got $rc)" test $rc = 0
check "good: no violation" has "$out/good.out" \
  "check_includes: 0 violation(s), 0 known (/dev/null), 0 stale known entries"

sh "$C" -a /dev/null "$F/bad" >"$out/bad.out" 2>&1
rc=$?
check "bad: exit 1 (got $rc)" test $rc = 1
while IFS= read -r line; do
  check "bad: reports '$line'" has "$out/bad.out" "$line"
done <<'EOF'
arrow engine/src/model/wall.c -> engine/src/observe/count.h
arrow runner/jobs/worker.c -> engine/src/model/grain.h
arrow runner/jobs/worker.c -> runner/cluster/slurm.h
arrow runner/report/fig.c -> runner/cli/args.h
cycle file engine/src/observe/fit.h engine/src/observe/front.h
cycle module engine/src/model/force engine/src/model/state
cycle module engine/src/observe/fit engine/src/observe/front
cycle module engine/src/model/grain engine/src/model/wall engine/src/observe/count
cycle room model observe
unresolved runner/report/fig.c:3 "missing.h"
    engine/src/model/state -> engine/src/model/force: engine/src/model/state.c:2 uses fx_force (defined in engine/src/model/force.c)
check_includes: 10 violation(s), 0 known (/dev/null), 0 stale known entries
EOF
check "bad: an include in a comment or a string is not one" \
  test "$(grep -c 'nothere\|io/save' "$out/bad.out")" = 0
check "bad: the room rule says what the room may use" has "$out/bad.out" \
  '    runner/report/fig.c:1 includes "cli/args.h": room report (runner/report) may not use room cli (runner/cli); it may use api queue util'

# Every violation allowed: exit 0.  One entry more: stale, exit 1.
grep -E '^(arrow|cycle|unresolved) ' "$out/bad.out" >"$out/allow"
sh "$C" -a "$out/allow" "$F/bad" >"$out/allowed.out" 2>&1
rc=$?
check "bad, all allowed: exit 0 (got $rc)" test $rc = 0
check "bad, all allowed: 10 known" has "$out/allowed.out" \
  "check_includes: 0 violation(s), 10 known ($out/allow), 0 stale known entries"
{ printf '# a comment line\n\n'; cat "$out/allow"; echo "cycle module engine/src/model/gone engine/src/model/state"; } \
  >"$out/allow_stale"
sh "$C" -a "$out/allow_stale" "$F/bad" >"$out/stale.out" 2>&1
rc=$?
check "bad, a stale entry: exit 1 (got $rc)" test $rc = 1
check "bad, a stale entry: named" has "$out/stale.out" \
  "stale cycle module engine/src/model/gone engine/src/model/state"

sh "$C" -g nonsense "$F/good" >"$out/usage.out" 2>&1
rc=$?
check "a bad option: exit 2 (got $rc)" test $rc = 2

finish
