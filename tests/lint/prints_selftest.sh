#!/bin/sh
# prints_selftest.sh: check_prints.sh can fail.  Two small trees under
# fixtures/prints/ laid out as runner/ is:
#   good  cli/ printing and exiting, util/exit.h's codes, and a report
#         module that writes only to FILE *s it opened, names stderr and
#         printf in comments and strings and in longer identifiers, and
#         forks a child that redirects its stderr and _exits: exit 0;
#   bad   fprintf(stderr), printf, puts, perror, fputs to stdout, exit(),
#         GP_EXIT_ and gp_exit_code, write(STDERR_FILENO) and _exit() in a
#         function that does not fork, a use after a comment ends on its
#         line, util/ beyond exit.[ch] (vprintf, putchar): each reported,
#         exit 1; its cli/ file, which does the same, is not.
# Usage: prints_selftest.sh SCRATCH_DIR
set -u
here=$(cd "$(dirname "$0")" && pwd)
C="$here/check_prints.sh"
F="$here/fixtures/prints"
name=lint_prints_selftest
out=${1:?usage: prints_selftest.sh SCRATCH_DIR}
. "$here/selftest_lib.sh"
# FILE USE: a report line starts with USE (FILE:LINE: WHAT)
reports() { cut -d: -f1-3 "$1" | grep -qxF -- "$2"; }

sh "$C" "$F/good" >"$out/good.out" 2>&1
rc=$?
check "good: exit 0 (got $rc)" test $rc = 0
check "good: no use" has "$out/good.out" \
  "check_prints: 0 use(s) in 0 of 1 file(s) outside runner/cli/"

sh "$C" "$F/bad" >"$out/bad.out" 2>&1
rc=$?
check "bad: exit 1 (got $rc)" test $rc = 1
while IFS= read -r use; do
  check "bad: reports '$use'" reports "$out/bad.out" "$use"
done <<'EOF'
runner/queue/db.c:4: stderr
runner/report/fig.c:5: stderr
runner/report/fig.c:6: a writer to the terminal
runner/report/fig.c:7: a writer to the terminal
runner/report/fig.c:8: a writer to the terminal
runner/report/fig.c:9: stdout
runner/report/fig.c:10: exit(
runner/report/fig.c:11: an exit status
runner/report/fig.c:14: the terminal outside a forked child
runner/report/fig.c:15: _exit( outside a forked child
runner/util/files.c:3: a writer to the terminal
EOF
check "bad: nothing else, and not cli/" has "$out/bad.out" \
  "check_prints: 11 use(s) in 3 of 3 file(s) outside runner/cli/"

sh "$C" "$F/good" "$F/bad" >"$out/usage.out" 2>&1
rc=$?
check "two roots: exit 2 (got $rc)" test $rc = 2
sh "$C" "$out" >"$out/noroot.out" 2>&1
rc=$?
check "a root without runner/: exit 2 (got $rc)" test $rc = 2

finish
