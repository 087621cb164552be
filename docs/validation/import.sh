#!/bin/sh
# import.sh CAMPAIGN_DB OUT_DB: a campaign database made anew from the files
# that `export.sh --split ... OUT_DB` wrote: OUT_DB (the queue and every
# result) and the profiles of each DIR/SWEEP.db beside it, DIR being OUT_DB
# without ".db".  A part's job that OUT_DB does not hold with the same hash
# is an error, and nothing is written.  CAMPAIGN_DB must not exist yet.
# Without --split, export.sh wrote one whole file: a copy of it is the
# campaign database, and import.sh makes the same copy.
set -eu
if [ $# -ne 2 ]; then
  echo "usage: import.sh CAMPAIGN_DB OUT_DB" >&2
  exit 2
fi
dst=$1
main=$2
[ -f "$main" ] || { echo "import.sh: $main: no such database" >&2; exit 2; }
[ ! -e "$dst" ] || { echo "import.sh: $dst exists; the campaign database is made only where there is none" >&2; exit 2; }
case $main in
*.db) ;;
*) echo "import.sh: OUT_DB must end in .db, not '$main'" >&2; exit 2 ;;
esac
dir=${main%.db}
tmp="$dst.tmp.$$"
trap 'rm -f "$tmp"' EXIT
cp "$main" "$tmp"
chmod u+w "$tmp"
n=0
for part in "$dir"/*.db; do
  [ -f "$part" ] || continue
  stray=$(sqlite3 "$tmp" "ATTACH '$part' AS p;
    SELECT count(*) FROM p.jobs pj LEFT JOIN main.jobs j ON j.id = pj.id AND j.hash = pj.hash
    WHERE j.id IS NULL;")
  [ "$stray" = 0 ] || { echo "import.sh: $part: $stray of its jobs are not $main's (id and hash)" >&2; exit 1; }
  sqlite3 "$tmp" "ATTACH '$part' AS p;
    INSERT OR IGNORE INTO main.profile_data SELECT * FROM p.profile_data;"
  n=$((n + 1))
done
mv "$tmp" "$dst"
trap - EXIT
echo "$dst: $main and $n parts"
