#!/bin/bash
# tables.sh GRAINPRESS [--check] [DOC]: the generated tables of
# docs/validation.md (or DOC), made anew from the committed databases.
# A generated table sits between the lines
#   <!-- generated: COMMAND -->
#   <!-- end of generated -->
# and is the output of COMMAND, run from the repository's root, one of
#   grainpress ARG...            (GRAINPRESS; every ARG ending in .db is a
#                                 copy of that database, migrated to
#                                 GRAINPRESS's schema, so an older
#                                 committed file still reads)
#   sqlite3 ARG... < SQLFILE     (sqlite3 -readonly; -markdown for a table)
# Nothing else runs.  Without --check the document is rewritten in place
# (and left as it was when a command fails); with --check nothing is
# written and the exit status is 1 when a table differs from what its
# command prints now (the diff on stderr): a table edited by hand, or a
# database committed without its tables.
set -euo pipefail
if [ $# -lt 1 ]; then
  echo "usage: tables.sh GRAINPRESS [--check] [DOC]" >&2
  exit 2
fi
G=$(realpath "$1")
shift
check=0
if [ "${1:-}" = --check ]; then
  check=1
  shift
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
doc=$(realpath "${1:-$root/docs/validation.md}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The migrated copy of each database the commands name, made once.
declare -A copies=()
copy_of() { # PATH (from the root): sets $copy
  if [ -z "${copies[$1]:-}" ]; then
    copies[$1]=$tmp/copy${#copies[@]}.db
    cp "$root/$1" "${copies[$1]}"
    "$G" status --db "${copies[$1]}" >/dev/null
  fi
  copy=${copies[$1]}
}

# run COMMAND: print its output (the block's new content)
run() {
  local cmd=$1 a copy
  local -a words args
  read -ra words <<<"$cmd"
  case ${words[0]} in
  grainpress)
    for a in "${words[@]:1}"; do
      if [[ $a == *.db ]]; then
        copy_of "$a"
        a=$copy
      fi
      args+=("$a")
    done
    (cd "$root" && "$G" "${args[@]}")
    ;;
  sqlite3)
    local sql=${cmd##* < }
    [[ $cmd == *" < "* ]] || { echo "tables.sh: '$cmd': sqlite3 needs '< SQLFILE'" >&2; return 2; }
    read -ra words <<<"${cmd% < *}"
    (cd "$root" && sqlite3 -readonly "${words[@]:1}" <"$sql")
    ;;
  *)
    echo "tables.sh: '$cmd': only grainpress and sqlite3 commands are run" >&2
    return 2
    ;;
  esac
}

out=$tmp/doc.md
: >"$out"
inside=0 blocks=0
while IFS= read -r line || [ -n "$line" ]; do
  if [ "$inside" = 1 ]; then
    if [ "$line" = '<!-- end of generated -->' ]; then
      inside=0
      printf '%s\n' "$line" >>"$out"
    fi
    continue
  fi
  printf '%s\n' "$line" >>"$out"
  if [[ $line =~ ^'<!-- generated: '(.*)' -->'$ ]]; then
    run "${BASH_REMATCH[1]}" >>"$out"
    inside=1
    blocks=$((blocks + 1))
  fi
done <"$doc"
if [ "$inside" = 1 ]; then
  echo "tables.sh: $doc: a generated table has no '<!-- end of generated -->' line" >&2
  exit 2
fi
if [ "$check" = 1 ]; then
  if ! diff -u "$doc" "$out" >&2; then
    echo "tables.sh: $doc: a generated table differs from its command's output" \
      "(run docs/validation/tables.sh GRAINPRESS to write them)" >&2
    exit 1
  fi
  echo "tables.sh: $blocks generated table(s) of $doc as their commands print them"
  exit 0
fi
cp "$out" "$doc"
echo "tables.sh: $blocks generated table(s) of $doc written"
