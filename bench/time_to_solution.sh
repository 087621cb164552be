#!/bin/sh
# time_to_solution.sh: the time-to-solution table of docs/performance.md
# from `grainpress cost` (every job's grains, steps and particle-steps) and
# rates measured with `grainpress bench` on this machine.
#
# usage: bench/time_to_solution.sh -b BUILD_DIR -1 R1 -p RPAIR -2 R2 -i RIMP -d DTRATIO FILE...
#   R1       particle-steps/s of one 1-thread job, the machine otherwise idle
#   RPAIR    particle-steps/s of each of two 1-thread jobs run side by side
#   R2       particle-steps/s of one 2-thread job
#   RIMP     particle-steps/s of each of two 1-thread implicit_damping jobs
#            side by side (its steps cost more: the CG solve)
#   DTRATIO  implicit default dt / explicit default dt (steps fall by it)
# Hours of a job: particle-steps / rate.  The 16-core workstation is
# extrapolated from this 2-core machine: 16 one-thread jobs at RPAIR each
# (every core busy, as measured here with both cores busy), or 8 two-thread
# jobs at R2 each; its study time is the study's particle-steps over the
# total rate (the queue keeps every slot busy; the last jobs' tail is not
# counted).
set -eu
build=build/perf
r1="" rpair="" r2="" rimp="" dtr=""
while getopts b:1:p:2:i:d:h opt; do
  case $opt in
    b) build=$OPTARG ;;
    1) r1=$OPTARG ;;
    p) rpair=$OPTARG ;;
    2) r2=$OPTARG ;;
    i) rimp=$OPTARG ;;
    d) dtr=$OPTARG ;;
    *) sed -n '2,18p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
for v in "$r1" "$rpair" "$r2" "$rimp" "$dtr"; do
  [ -n "$v" ] || { echo "time_to_solution.sh: -1, -p, -2, -i and -d are required" >&2; exit 2; }
done
[ $# -ge 1 ] || { echo "time_to_solution.sh: no job files" >&2; exit 2; }
gp="$build/grainpress"
[ -x "$gp" ] || { echo "time_to_solution.sh: $gp not found" >&2; exit 2; }
"$gp" cost "$@" | awk -v r1="$r1" -v rp="$rpair" -v r2="$r2" -v ri="$rimp" -v dtr="$dtr" '
  $1 == "D" || $1 == "total" || NF < 11 { next }
  {
    # D W phi0 I N steps X p-steps stop p-stop job...: the full travel
    n = $5; steps = $6; ps = $8
    job = $11; for (k = 12; k <= NF; k++) job = job " " $k
    sub(/^jobs\//, "", job)
    f = job; sub(/ .*/, "", f)
    tot[f] += ps; all += ps; pi = ps / dtr; toti[f] += pi; alli += pi
    printf "| %s | %d | %.3g | %.2g | %.3g | %.3g | %.3g | %.3g |\n", job, n, steps, ps,
           ps / r1 / 3600, ps / r2 / 3600, ps / rp / 3600, pi / ri / 3600
  }
  END {
    for (f in tot)
      printf "| **%s, all jobs** | | | %.2g | %.3g | %.3g | %.3g (2 at a time: %.3g) | %.3g (2 at a time: %.3g) |\n",
             f, tot[f], tot[f] / r1 / 3600, tot[f] / r2 / 3600, tot[f] / rp / 3600,
             tot[f] / (2 * rp) / 3600, toti[f] / ri / 3600, toti[f] / (2 * ri) / 3600
    printf "\nWhole study (%.2g particle-steps explicit):\n", all
    printf "- this 2-core machine, 2 jobs x 1 thread: %.3g h explicit, %.3g h implicit_damping\n",
           all / (2 * rp) / 3600, alli / (2 * ri) / 3600
    printf "- 16-core workstation, 16 jobs x 1 thread: %.3g h explicit, %.3g h implicit_damping\n",
           all / (16 * rp) / 3600, alli / (16 * ri) / 3600
    printf "- 16-core workstation, 8 jobs x 2 threads: %.3g h explicit\n", all / (8 * r2) / 3600
  }'
