#!/bin/bash
# git_revision.sh SCRIPT GRAINPRESS HEADER [CMAKE]: the build-time revision stamp.
# - cmake/git_revision.cmake writes `git describe --always --dirty` of a
#   tree into a header, rewrites it after a commit and when the tree gets
#   dirty, leaves it untouched while the revision stays, and writes
#   "unknown" outside a git tree;
# - the grainpress binary reports the revision of its build's header.
# Exit 77 (skipped) without git.
set -eu
script=$1 gp=$2 header=$3 cmake=${4:-cmake}
command -v git >/dev/null || { echo "no git here: skipped"; exit 77; }
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
stamp() { "$cmake" -DSRC="$1" -DOUT="$2" -P "$script"; }
rev_of() { sed -n 's/^#define GP_GIT_REVISION "\(.*\)"$/\1/p' "$1"; }

git init -q "$d/src"
g() { git -C "$d/src" -c user.email=t@example.org -c user.name=t "$@"; }
echo one >"$d/src/f"
g add f
g commit -qm one
out=$d/gp_revision.h
stamp "$d/src" "$out"
[ "$(rev_of "$out")" = "$(g describe --always --dirty)" ] || fail "first stamp: $(cat "$out")"

# the same revision: the header is not rewritten (nothing recompiles)
touch -d '2001-02-03 04:05:06' "$out"
before=$(stat -c %Y "$out")
stamp "$d/src" "$out"
[ "$(stat -c %Y "$out")" = "$before" ] || fail "rewritten with the revision unchanged"

# a commit after the first build: the next build stamps the new revision
first=$(rev_of "$out")
echo two >"$d/src/f"
g commit -qam two
stamp "$d/src" "$out"
now=$(rev_of "$out")
[ "$now" = "$(g describe --always --dirty)" ] && [ "$now" != "$first" ] ||
  fail "after a commit: $now (was $first)"

# an edited tree is dirty
echo three >"$d/src/f"
stamp "$d/src" "$out"
case "$(rev_of "$out")" in *-dirty) ;; *) fail "edited tree not dirty: $(rev_of "$out")" ;; esac

# outside a git tree
mkdir "$d/plain"
stamp "$d/plain" "$d/plain.h"
[ "$(rev_of "$d/plain.h")" = unknown ] || fail "outside git: $(cat "$d/plain.h")"

# the binary reports its build's header
want=$(rev_of "$header")
[ -n "$want" ] || fail "no revision in $header"
"$gp" --version | grep -qF "($want)" || fail "grainpress --version: $("$gp" --version), header: $want"
echo "git_revision: ok"
