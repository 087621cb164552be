#!/bin/sh
# run.sh BUILD_DIR [SECONDS]: fuzz each target of tests/fuzz for SECONDS
# (default 30) with libFuzzer, starting from its corpus in tests/fuzz/corpus.
# New inputs go to BUILD_DIR/fuzz-work/<target> (not into the repository);
# a crash, leak or sanitizer report leaves BUILD_DIR/fuzz-work/<target>-crash-*
# and makes this script exit 1: copy that file into corpus/<target>/ as a
# regression input and fix the bug.  Prints one line per target: runs,
# seconds, coverage, result.
set -u
B=$(cd "$1" && pwd)
T=${2:-30}
SRC=$(cd "$(dirname "$0")" && pwd)
W=$B/fuzz-work
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$SRC/lsan.supp # an HDF5 leak, see there
mkdir -p "$W"
bad=0
for t in jobfile set snaplist checkpoint; do
  mkdir -p "$W/$t"
  "$B/fuzz/fuzz_$t" -max_total_time="$T" -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$W/$t-" "$W/$t" "$SRC/corpus/$t" >"$W/$t.log" 2>&1
  rc=$?
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$W/$t.log")
  cov=$(grep -o 'cov: [0-9]*' "$W/$t.log" | tail -1)
  if [ $rc -ne 0 ] || ls "$W/$t"-crash-* "$W/$t"-leak-* "$W/$t"-timeout-* "$W/$t"-oom-* >/dev/null 2>&1; then
    echo "fuzz_$t: ${runs:-?} runs in $T s, $cov: FOUND A PROBLEM (exit $rc), see $W/$t.log"
    grep -m3 -E "ERROR|SUMMARY|runtime error" "$W/$t.log" | sed 's/^/    /'
    bad=1
  else
    echo "fuzz_$t: ${runs:-?} runs in $T s, $cov, $(ls "$W/$t" | wc -l) new inputs: nothing found"
  fi
done
exit $bad
