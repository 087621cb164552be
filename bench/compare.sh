#!/bin/sh
# compare.sh: grainpress bench at 1 and 2 threads and LIGGGHTS 3.8 on one
# core, on the same problem (the grainpress settled state exported with
# --write-lammps and read by bench/liggghts/in.bench), in one invocation,
# runs interleaved, medians side by side.  docs/performance.md records its
# output.
#
# usage: bench/compare.sh [-b BUILD_DIR] [-n STEPS] [-r REPEATS] [-c CACHE_DIR] [-p CPUS]
#   BUILD_DIR  where the grainpress binary is (default build/bench)
#   STEPS      timed piston steps per run (default 3000)
#   REPEATS    runs of each code (default 3); the median is reported
#   CPUS       e.g. "0,1": the one-thread runs of both codes again on each
#              of these CPUs (taskset), compared CPU by CPU; for a VM whose
#              cores run at different speeds
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build="$root/build/bench"
steps=3000
repeats=3
cache=""
cpus=""
while getopts b:n:r:c:p:h opt; do
  case $opt in
    b) build=$OPTARG ;;
    n) steps=$OPTARG ;;
    r) repeats=$OPTARG ;;
    c) cache=$OPTARG ;;
    p) cpus=$(echo "$OPTARG" | tr ',' ' ') ;;
    *) sed -n '2,15p' "$0"; exit 2 ;;
  esac
done
gp="$build/grainpress"
[ -x "$gp" ] || { echo "compare.sh: $gp not found (build first, or -b DIR)" >&2; exit 2; }
command -v liggghts >/dev/null || { echo "compare.sh: liggghts not on PATH (apt install liggghts)" >&2; exit 2; }
case $steps in ''|*[!0-9]*) echo "compare.sh: -n $steps must be a positive integer" >&2; exit 2 ;; esac
case $repeats in ''|*[!0-9]*|0) echo "compare.sh: -r $repeats must be a positive integer" >&2; exit 2 ;; esac
for c in $cpus; do
  case $c in *[!0-9]*) echo "compare.sh: -p: '$c' is not a CPU number (e.g. -p 0,1)" >&2; exit 2 ;; esac
  [ "$c" -lt "$(nproc)" ] || { echo "compare.sh: -p: CPU $c not below nproc $(nproc)" >&2; exit 2; }
done
[ -z "$cpus" ] || command -v taskset >/dev/null || { echo "compare.sh: -p needs taskset (util-linux)" >&2; exit 2; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/gp-compare.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
cacheopt=""
[ -n "$cache" ] && cacheopt="--cache $cache"

# The settled state (from the cache, or settled now: not timed) as a data file.
# shellcheck disable=SC2086
"$gp" bench --steps 1 $cacheopt --write-lammps "$tmp/bench.data" > "$tmp/prep.out"
u=$(awk -F': ' '$1 == "piston_speed" {print $2}' "$tmp/prep.out")
skin=$(awk -F': ' '$1 == "skin" {print $2}' "$tmp/prep.out")
dt=$(awk -F': ' '$1 == "dt" {print $2}' "$tmp/prep.out")
n=$(awk -F': ' '$1 == "particles" {print $2}' "$tmp/prep.out")

load0=$(cut -d' ' -f1-3 /proc/loadavg)
: > "$tmp/rates"
# one LIGGGHTS run, its rate into the rates file under the name $1; the
# command prefix after it (taskset) runs it
liggghts_run() {
  name=$1
  shift
  (cd "$here/liggghts" && OMP_NUM_THREADS=1 "$@" liggghts -in in.bench -log none -nocite \
      -var data "$tmp/bench.data" -var steps "$steps" -var settle_steps 0 \
      -var dt "$dt" -var u "$u" -var skin "$skin") > "$tmp/lig.out" 2>&1 ||
    { cat "$tmp/lig.out" >&2; echo "compare.sh: liggghts failed" >&2; exit 1; }
  # the last "Loop time" is the piston stage
  loop=$(grep "^Loop time of" "$tmp/lig.out" | tail -n 1)
  r=$(echo "$loop" | awk '{ printf "%.6g", $12 * $9 / $4 }')
  echo "$name 1 $r" >> "$tmp/rates"
}
i=1
while [ "$i" -le "$repeats" ]; do
  for t in 1 2; do
    # shellcheck disable=SC2086
    OMP_NUM_THREADS=$t "$gp" bench --threads "$t" --steps "$steps" $cacheopt > "$tmp/gp$t.out"
    r=$(tail -n 1 "$tmp/gp$t.out" | awk '{print $2}')
    echo "grainpress $t $r" >> "$tmp/rates"
  done
  # 2 threads again with idle threads sleeping at barriers instead of spinning:
  # on a machine shared with other work a spinning thread steals the core the
  # thread it waits for needs (docs/performance.md)
  # shellcheck disable=SC2086
  OMP_NUM_THREADS=2 OMP_WAIT_POLICY=passive "$gp" bench --threads 2 --steps "$steps" $cacheopt > "$tmp/gp2p.out"
  r=$(tail -n 1 "$tmp/gp2p.out" | awk '{print $2}')
  echo "grainpress-passive 2 $r" >> "$tmp/rates"
  liggghts_run liggghts env
  for c in $cpus; do
    # shellcheck disable=SC2086
    OMP_NUM_THREADS=1 taskset -c "$c" "$gp" bench --threads 1 --steps "$steps" $cacheopt > "$tmp/gpc.out"
    echo "grainpress@cpu$c 1 $(tail -n 1 "$tmp/gpc.out" | awk '{print $2}')" >> "$tmp/rates"
    liggghts_run "liggghts@cpu$c" taskset -c "$c"
  done
  i=$((i + 1))
done

cpu=$(grep -m1 "model name" /proc/cpuinfo | sed 's/.*: //')
echo "machine: $(uname -n), nproc $(nproc), CPU: $cpu; $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "load average: at start $load0; at end $(cut -d' ' -f1-3 /proc/loadavg)"
echo "grainpress: $("$gp" --version 2>/dev/null | head -n 1) $(git -C "$root" describe --always --dirty 2>/dev/null)"
echo "problem: $n grains, D=5 W=10 X=60, I=0.01 (u=$u), dt=$dt, skin=$skin, $steps timed steps, $repeats runs each (median)"
echo "LIGGGHTS: $(liggghts -h < /dev/null 2>&1 | head -n 1 | sed 's/ *(/ (/')"
awk -v steps="$steps" '
  { key = $1 " " $2; v[key, ++cnt[key]] = $3; if (!(key in seen)) { seen[key] = 1; order[++nk] = key } }
  function median(key,   m, i, j, t, a) {
    m = cnt[key]; for (i = 1; i <= m; i++) a[i] = v[key, i]
    for (i = 1; i <= m; i++) for (j = i + 1; j <= m; j++) if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
    return (m % 2) ? a[(m + 1) / 2] : 0.5 * (a[m / 2] + a[m / 2 + 1])
  }
  function runs(key,   s, i) { s = ""; for (i = 1; i <= cnt[key]; i++) s = s (i > 1 ? " " : "") sprintf("%.3g", v[key, i]); return s }
  END {
    lig = median("liggghts 1"); g1 = median("grainpress 1"); g2 = median("grainpress 2")
    printf "%-12s %7s %22s %10s   %s\n", "code", "threads", "particle_steps_per_s", "vs LIGGGHTS", "runs"
    for (k = 1; k <= nk; k++) {
      split(order[k], p, " "); m = median(order[k])
      printf "%-12s %7d %22.4g %10.2f   %s\n", p[1], p[2], m, m / lig, runs(order[k])
    }
    g2p = median("grainpress-passive 2")
    printf "speed-up grainpress 1 -> 2 threads: %.2f (OMP_WAIT_POLICY=passive: %.2f)\n", g2 / g1, g2p / g1
    best = 0
    for (k = 1; k <= nk; k++) {
      split(order[k], p, " ")
      if (p[1] !~ /^grainpress@/) continue
      c = substr(p[1], 11); m = median(order[k]); l = median("liggghts" c " 1")
      printf "pinned to %s: grainpress %.4g, LIGGGHTS %.4g, ratio %.2f; 2 threads / this 1 thread %.2f\n",
             substr(c, 5), m, l, m / l, g2 / m
      if (m > best) best = m
    }
    if (best > 0) printf "speed-up 1 -> 2 threads against the faster pinned core: %.2f\n", g2 / best
    printf "targets: >= 3.00 vs LIGGGHTS on one core (%s), >= 1.85 from 1 to 2 threads (%s)\n",
           (g1 / lig >= 3) ? "met" : "NOT met", (g2 / g1 >= 1.85) ? "met" : "NOT met"
  }' "$tmp/rates"
