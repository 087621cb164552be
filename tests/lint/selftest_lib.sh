# selftest_lib.sh: what the lint checkers' selftests share (selftest.sh,
# prints_selftest.sh source it with name and out set: the test's name and
# its scratch folder, which is made here).
#   check DESCRIPTION CMD...  "ok" when CMD succeeds, else "FAIL" (counted)
#   has FILE LINE             LINE is a whole line of FILE
#   finish                    the verdict; exit 1 when a check failed
mkdir -p "$out" || exit 1
fails=0
check() {
  d=$1; shift
  if "$@"; then printf 'ok   %s\n' "$d"; else printf 'FAIL %s\n' "$d"; fails=$((fails + 1)); fi
}
has() { grep -qxF -- "$2" "$1"; }
finish() {
  if [ $fails -ne 0 ]; then
    printf '%s: %d check(s) failed (outputs in %s)\n' "$name" $fails "$out"
    exit 1
  fi
  printf '%s: all checks passed\n' "$name"
}
