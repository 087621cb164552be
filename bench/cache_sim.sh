#!/bin/sh
# cache_sim.sh: the memory traffic of the step loop, per particle-step, in
# a simulated cache (valgrind's callgrind), so that beds of different sizes
# can be compared on a machine without hardware counters or while it is
# busy: the counts do not depend on the load.
#
# usage: bench/cache_sim.sh GRAINPRESS STEPS [BENCH OPTION...]
#   GRAINPRESS  the grainpress binary (a Release or RelWithDebInfo build)
#   STEPS       timed steps to simulate (a few dozen: callgrind runs the
#               step loop some 50 times slower)
#   the rest goes to `grainpress bench` (--W, --X, --travel, --cache ...);
#   the bench's cached state must exist already (settling under callgrind
#   would take hours): run the same bench once without this script first.
# Prints, per particle-step of the timed steps (callgrind collects inside
# gp_sim_step only): instructions, L1 data misses (32 KiB, 8-way), misses
# of a 1 MiB 16-way last level (a core's L2 on the machine of
# docs/performance.md) and of a 32 MiB 16-way one (its L3), each miss a
# 64-byte line from the level below.  valgrind reports no AVX-512, so the
# AVX2 clones of the hot loops run: fewer instructions than the baseline
# clone, more than the AVX-512 one; the misses follow the data, not the
# clone.
set -eu
if [ $# -lt 2 ]; then sed -n '2,22p' "$0"; exit 2; fi
gp=$1 steps=$2
shift 2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
n=$("$gp" bench --steps "$steps" "$@" | sed -n 's/^particles: //p')
[ -n "$n" ] || { echo "cache_sim.sh: the bench did not run" >&2; exit 1; }
for ll in 1048576 33554432; do
  valgrind --tool=callgrind --simulate-cache=yes --I1=32768,8,64 --D1=32768,8,64 \
    --LL=$ll,16,64 --collect-atstart=no --toggle-collect=gp_sim_step \
    --callgrind-out-file="$out/cg.$ll" "$gp" bench --steps "$steps" "$@" >"$out/bench.$ll" \
    2>"$out/vg.$ll" || { cat "$out/vg.$ll" >&2; exit 1; }
done
# the totals line of callgrind_annotate: Ir Dr Dw I1mr D1mr D1mw ILmr DLmr DLmw
tot() { callgrind_annotate "$out/cg.$1" 2>/dev/null | sed -n 's/,//g; s/ ([^)]*)//g; /PROGRAM TOTALS/p'; }
set -- $(tot 1048576)
ir=$1 d1=$(($5 + $6)) l2=$(($8 + $9))
set -- $(tot 33554432)
l3=$(($8 + $9))
awk -v n="$n" -v s="$steps" -v ir="$ir" -v d1="$d1" -v l2="$l2" -v l3="$l3" 'BEGIN {
  ps = n * s
  printf "particles %d, steps %d: per particle-step %.0f instructions, %.2f L1d misses, %.2f misses of 1 MiB, %.3f of 32 MiB\n",
    n, s, ir / ps, d1 / ps, l2 / ps, l3 / ps }'
