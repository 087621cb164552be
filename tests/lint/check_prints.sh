#!/bin/sh
# check_prints.sh: only runner/cli/ talks to the terminal or picks the exit
# status; the library below it (queue/, jobs/, cluster/, report/, util/)
# returns a gp_rc with its message and hands notices to a sink cli/ gives
# it.  It reads every .c and .h below runner/ of a tree but runner/cli/ and
# runner/util/exit.[ch] (the exit codes themselves) and fails (exit 1) on a
# use of
#   stdout, stderr            the terminal's streams (fprintf(stderr, ...),
#                             fputs(s, stdout), fflush(stdout), ...);
#   printf( puts( putchar( perror( vprintf(   the writers to stdout/stderr;
#   exit(                     ending the process;
#   GP_EXIT_..., gp_exit_code choosing an exit status (util/exit.h);
#   _exit(, STDOUT_FILENO, STDERR_FILENO   outside a function that calls
#                             fork(): in one, they are the forked child's
#                             (its end after a failed exec, its redirected
#                             output), never the command's.
# Writes to a FILE * the code opened (fprintf(f, ...), fputs(s, gp),
# snprintf) are files, not the terminal, and pass.  Comments and string
# literals are stripped first, so a message may say "printf" or "stderr".
#
# Usage: check_prints.sh [ROOT]   (ROOT: the source tree; default: the
# repository this script is in).  Output: one line per use, FILE:LINE: WHAT
# then the line, then a summary; exit 0 when there is none, 1 when there
# is, 2 on a usage error.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
[ $# -le 1 ] || { echo "usage: $0 [ROOT]" >&2; exit 2; }
root=${1:-$here/../..}
[ -d "$root/runner" ] || { echo "$0: $root has no runner/ folder" >&2; exit 2; }
cd "$root"
files=$(find runner -type f -name '*.[ch]' ! -path 'runner/cli/*' ! -path 'runner/util/exit.[ch]' |
  LC_ALL=C sort)
[ -n "$files" ] || { echo "$0: no .c or .h files below $root/runner outside runner/cli" >&2; exit 2; }

# The program: strip() (comments and literals out) from strip.awk, which
# check_includes.sh reads too, then this.
# shellcheck disable=SC2086 # the file list is split on purpose (no blanks in names)
LC_ALL=C awk -v sq="'" "$(cat "$here/strip.awk")"'
FNR == 1 { nfiles++; incomment = 0; depth = 0; forked = 0 }
{
  code = strip($0)
  if (depth > 0 && code ~ /(^|[^A-Za-z0-9_])fork[ \t]*\(/) forked = 1
  find(code, "(^|[^A-Za-z0-9_])stdout([^A-Za-z0-9_]|$)", "stdout", 0)
  find(code, "(^|[^A-Za-z0-9_])stderr([^A-Za-z0-9_]|$)", "stderr", 0)
  find(code, "(^|[^A-Za-z0-9_])(printf|vprintf|puts|putchar|perror)[ \t]*\\(", "a writer to the terminal", 0)
  find(code, "(^|[^A-Za-z0-9_])exit[ \t]*\\(", "exit(", 0)
  find(code, "(^|[^A-Za-z0-9_])(GP_EXIT_[A-Za-z0-9_]*|gp_exit_code)([^A-Za-z0-9_]|$)", "an exit status", 0)
  find(code, "(^|[^A-Za-z0-9_])_exit[ \t]*\\(", "_exit( outside a forked child", 1)
  find(code, "(^|[^A-Za-z0-9_])STD(OUT|ERR)_FILENO([^A-Za-z0-9_]|$)", "the terminal outside a forked child", 1)
  braces(code)
}
END {
  printf "check_prints: %d use(s) in %d of %d file(s) outside runner/cli/\n", nuses, nbad, nfiles
  exit (nuses > 0)
}

# One use of what on this line (child: allowed in a function that forks).
function find(s, re, what, child) {
  if (s !~ re) return
  if (child && forked && depth > 0) return
  if (!(FILENAME in bad)) { bad[FILENAME] = 1; nbad++ }
  nuses++
  line = $0; sub(/^[ \t]+/, "", line)
  print FILENAME ":" FNR ": " what ": " line
}

# Function bodies: depth > 0 inside braces; leaving depth 0 ends one.
function braces(s,   i, c) {
  for (i = 1; i <= length(s); i++) {
    c = substr(s, i, 1)
    if (c == "{") depth++
    else if (c == "}" && --depth == 0) forked = 0
  }
}
' $files
