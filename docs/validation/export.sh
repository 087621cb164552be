#!/bin/sh
# export.sh [--split] CAMPAIGN_DB OUT_DB [MAX_MB]: the results of a campaign
# database as files to commit: jobs, events, samples, summaries and the
# profiles, no checkpoints (those live in the run directories, never in the
# database).  The campaign is copied once with SQLite's online backup (the
# workers may go on writing meanwhile) and every file is made from that one
# copy.  A file over MAX_MB (default 19) keeps the profiles of every k-th
# sample of each job and of its last one, k = 2, 3, 4, ... until it fits;
# the samples and the summaries (computed from every profile while the job
# ran) stay whole.
#
# Without --split OUT_DB is the whole database; prints k (1: nothing dropped).
#
# With --split OUT_DB holds every job, event, sample and summary, and of the
# profiles only each job's first and last (the queue and every result; what
# the tables and `grainpress report --paper` read), and each sweep with
# profiles gets the file DIR/SWEEP.db, DIR being OUT_DB without ".db": the
# jobs of that sweep alone, with their events, samples, summaries and
# profiles (the jobs without a sweep go to DIR/_.db).  Prints one line
# "FILE k" for each file.  import.sh puts them together again.
set -eu
split=0
if [ "${1:-}" = --split ]; then
  split=1
  shift
fi
if [ $# -lt 2 ]; then
  echo "usage: export.sh [--split] CAMPAIGN_DB OUT_DB [MAX_MB]" >&2
  exit 2
fi
src=$1
out=$2
max_mb=${3:-19}
case $max_mb in
'' | *[!0-9]*) echo "export.sh: MAX_MB must be a whole number of megabytes, not '$max_mb'" >&2; exit 2 ;;
esac
[ -f "$src" ] || { echo "export.sh: $src: no such database" >&2; exit 2; }
case $out in
*.db) ;;
*) echo "export.sh: OUT_DB must end in .db, not '$out'" >&2; exit 2 ;;
esac
dir=${out%.db}
work=$(mktemp -d "${TMPDIR:-/tmp}/export.XXXXXX")
trap 'rm -rf "$work"' EXIT
sqlite3 "$src" ".timeout 30000" ".backup '$work/snap.db'"
sqlite3 "$work/snap.db" "PRAGMA journal_mode = DELETE;" >/dev/null

# The profiles of the samples of the jobs that are neither the first (idx 0),
# nor the last, nor, when K > 0, a multiple of K.
drop_profiles() { # FILE K
  sqlite3 "$1" "DELETE FROM profile_data WHERE (job_id, step) IN (
      SELECT d.job_id, d.step FROM sample_data d
      WHERE d.idx != 0 AND ($2 = 0 OR d.idx % $2 != 0)
        AND d.idx < (SELECT max(e.idx) FROM sample_data e WHERE e.job_id = d.job_id));
    VACUUM;" >/dev/null
}

# fit FILE OUT: FILE thinned in place at the first k that fits; prints k.
# An error (naming OUT) when even each job's first and last profile alone
# are too many.
fit() {
  cp "$1" "$work/whole.db"
  sqlite3 "$1" "VACUUM;" >/dev/null
  fits "$1" && { echo 1; return 0; }
  drop_profiles "$1" 0
  fits "$1" || {
    echo "export.sh: $2 does not fit $max_mb MB even with each job's first and last profile alone" >&2
    return 1
  }
  k=1
  while :; do
    k=$((k + 1))
    cp "$work/whole.db" "$1"
    drop_profiles "$1" "$k"
    ! fits "$1" || break
  done
  echo "$k"
}
fits() { [ "$(stat -c %s "$1")" -le $((max_mb * 1024 * 1024)) ]; } # FILE
same_but_counter() { # A B (cmp -l counts bytes from 1)
  [ "$(stat -c %s "$1")" = "$(stat -c %s "$2")" ] || return 1
  [ -z "$(cmp -l "$1" "$2" | awk '$1 < 25 || ($1 > 28 && $1 < 93) || $1 > 96 { print; exit }')" ]
}

# put FILE OUT: FILE becomes OUT, by a rename beside OUT.  An OUT that
# differs from FILE only in the header's change counter (bytes 24-27 and
# 92-95: how many writes made the copy, not what it holds; a part thinned
# once and then exported from an imported copy has another) is left as it
# is, so that a sweep whose jobs did not move keeps its file byte for byte.
put() {
  [ -f "$2" ] && same_but_counter "$1" "$2" && return 0
  cp "$1" "$2.tmp.$$"
  mv "$2.tmp.$$" "$2"
}

if [ "$split" = 0 ]; then
  k=$(fit "$work/snap.db" "$out")
  put "$work/snap.db" "$out"
  echo "$k"
  exit 0
fi

# part NAME: the jobs of sweep NAME alone ("_": the jobs without a sweep),
# thinned to fit, as $work/parts/NAME.db; prints k
part() {
  sw=$1
  [ "$sw" != _ ] || sw=
  cp "$work/snap.db" "$work/parts/$1.db"
  sqlite3 "$work/parts/$1.db" "
    CREATE TEMP TABLE other AS SELECT id FROM jobs WHERE sweep != '$sw';
    DELETE FROM profile_data WHERE job_id IN other;
    DELETE FROM sample_data WHERE job_id IN other;
    DELETE FROM summaries WHERE job_id IN other;
    DELETE FROM events WHERE job_id IN other;
    DELETE FROM jobs WHERE id IN other;" >/dev/null
  fit "$work/parts/$1.db" "$dir/$1.db"
}

# Every sweep is checked to be a file name before anything is made.
bad=$(sqlite3 "$work/snap.db" "SELECT DISTINCT sweep FROM jobs
  WHERE sweep GLOB '*[^A-Za-z0-9._-]*' OR sweep GLOB '.*' OR sweep = '_' LIMIT 1")
[ -z "$bad" ] || { echo "export.sh --split: sweep '$bad' is not a file name ([A-Za-z0-9._-], no leading dot, not '_')" >&2; exit 2; }
# the parts: every sweep with a profile, "_" for the jobs without one
names=$(sqlite3 "$work/snap.db" "SELECT DISTINCT CASE j.sweep WHEN '' THEN '_' ELSE j.sweep END AS name
  FROM jobs j WHERE EXISTS (SELECT 1 FROM profile_data p WHERE p.job_id = j.id)
  ORDER BY name = '_', name")

mkdir "$work/parts"
lines=""
for s in $names; do
  k=$(part "$s")
  lines="$lines$dir/$s.db $k
"
done
drop_profiles "$work/snap.db" 0
k=$(fit "$work/snap.db" "$out")

# Everything fits: the files replace the old ones, the parts first.
mkdir -p "$dir"
for s in $names; do put "$work/parts/$s.db" "$dir/$s.db"; done
put "$work/snap.db" "$out"
printf '%s' "$lines"
echo "$out $k"
