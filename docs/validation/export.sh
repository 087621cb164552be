#!/bin/sh
# export.sh CAMPAIGN_DB OUT_DB [MAX_MB]: the results of a campaign database
# as a file to commit: jobs, events, samples, summaries and the profiles,
# no checkpoints (those live in the run directories, never in the database).
# A database over MAX_MB (default 19) keeps the profiles of every k-th
# sample of each job and of its last one, k = 2, 3, 4, ... until it fits;
# the samples and the summaries (computed from every profile while the job
# ran) stay whole.  The copy is made with SQLite's online backup, so the
# workers may go on writing meanwhile.  Prints k (1: nothing dropped).
set -eu
src=$1
out=$2
max_mb=${3:-19}
[ -f "$src" ] || { echo "export.sh: $src: no such database" >&2; exit 2; }
tmp="$out.tmp.$$"
trap 'rm -f "$tmp"' EXIT
rm -f "$tmp"
sqlite3 "$src" ".timeout 30000" ".backup '$tmp'"
sqlite3 "$tmp" "PRAGMA journal_mode = DELETE; VACUUM;" >/dev/null
k=1
while [ "$(stat -c %s "$tmp")" -gt $((max_mb * 1024 * 1024)) ]; do
  k=$((k + 1))
  rm -f "$tmp"
  sqlite3 "$src" ".timeout 30000" ".backup '$tmp'"
  sqlite3 "$tmp" "PRAGMA journal_mode = DELETE;
    DELETE FROM profile_data WHERE (job_id, step) IN (
      SELECT d.job_id, d.step FROM sample_data d
      WHERE d.idx % $k != 0
        AND d.idx < (SELECT max(e.idx) FROM sample_data e WHERE e.job_id = d.job_id));
    VACUUM;" >/dev/null
  [ "$k" -lt 50 ] || { echo "export.sh: does not fit $max_mb MB even at k = 50" >&2; exit 1; }
done
mv "$tmp" "$out"
trap - EXIT
echo "$k"
