#!/bin/sh
# beds.sh: the particle-steps per second of a large bed against the
# benchmark bed's, side by side: ROUNDS rounds, each timing the benchmark
# bed and then every large bed once, one thread, so that the machine's
# slow spells fall on all of them alike; prints every rate, each bed's
# median and its median ratio to the benchmark bed's, and the load average
# before and after.
#
# usage: bench/beds.sh GRAINPRESS STEPS ROUNDS [BED...]
#   GRAINPRESS  the grainpress binary (a Release build for figures)
#   STEPS       timed steps a run (of each bed)
#   ROUNDS      rounds (5 for a figure)
#   BED         the large beds' bench options, one quoted word each
#               (default: "--W 20 --X 178 --I 0.1 --travel 20")
# The benchmark bed runs with the same --I and --travel as the first large
# bed, so that both time a compacted, sheared bed.  Every state must be in
# the bench's cache already (run each bench once first: a large bed's
# travel takes an hour or more), or the first round times nothing extra
# but takes that long.
set -eu
if [ $# -lt 3 ]; then sed -n '2,20p' "$0"; exit 2; fi
gp=$1 steps=$2 rounds=$3
shift 3
[ $# -gt 0 ] || set -- "--W 20 --X 178 --I 0.1 --travel 20"
# the benchmark bed's start: the first bed's --I and --travel
small=$(echo "$1" | awk '{ for (k = 1; k < NF; k++) if ($k == "--I" || $k == "--travel") printf "%s %s ", $k, $(k + 1) }')
# "RATE GRAINS" of one bench run
rate() { "$gp" bench --steps "$steps" $1 | awk '/^particles: / { n = $2 } /^particle_steps_per_s: / { r = $2 } END { print r, n }'; }
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "revision: $("$gp" --version 2>/dev/null | head -1)"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
r=1
while [ "$r" -le "$rounds" ]; do
  echo "0 $(rate "$small")" >>"$out"
  b=1
  for bed in "$@"; do
    echo "$b $(rate "$bed")" >>"$out"
    b=$((b + 1))
  done
  r=$((r + 1))
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
med() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
grains() { awk -v b="$1" '$1 == b { n = $3 } END { print n }' "$out"; }
m0=$(awk '$1 == 0 { print $2 }' "$out" | med)
echo "benchmark bed ($small): $(grains 0) grains, rates $(awk '$1 == 0 { printf "%s ", $2 }' "$out"), median $m0"
b=1
for bed in "$@"; do
  # per-round ratios, each against the same round's benchmark bed
  ratio=$(awk -v b="$b" '$1 == 0 { s = $2 } $1 == b { print $2 / s }' "$out" | med)
  echo "bed $bed: $(grains "$b") grains, rates $(awk -v b="$b" '$1 == b { printf "%s ", $2 }' "$out"), median $(awk -v b="$b" '$1 == b { print $2 }' "$out" | med), median ratio $ratio"
  b=$((b + 1))
done
