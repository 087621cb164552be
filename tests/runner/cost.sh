# cost.sh: `grainpress cost` sizes jobs before they run.
#   1. Its step count is the step the real run ends at, and particle-steps
#      = N x steps; hours = particle-steps / rate / 3600.
#   2. Bad input (a rate <= 0, a bad parameter, no jobs) exits 2 with the
#      value named, and no database or file is created.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_cost
JOB=("${SMALL[@]}" --set s_max=2)
"$G" cost --rate 1e6 "${JOB[@]}" >cost.txt 2>cost.err
check_eq "cost: exit status" "$?" 0
read -r D W phi0 I N steps X ps hours rest < <(sed -n 2p cost.txt)
check_eq "cost: D of the job" "$D" 2
check "cost: N > 0" [ "${N:-0}" -gt 0 ]
check_eq "cost: particle-steps = N x steps" \
  "$(awk -v n="$N" -v s="$steps" -v p="$ps" 'BEGIN { print (n * s / p > 0.999 && n * s / p < 1.001) }')" 1
check_eq "cost: hours = particle-steps / rate / 3600" \
  "$(awk -v p="$ps" -v h="$hours" 'BEGIN { r = p / 1e6 / 3600 / h; print (r > 0.99 && r < 1.01) }')" 1
check_match "cost: a total line" cost.txt "^total 1 job\(s\): "
check "cost: no database created" [ ! -e grainpress.db ]
"$G" run --db a.db "${JOB[@]}" >run.log 2>&1
check_eq "the job ran" "$?" 0
check_eq "cost: steps = the step the run ended at" \
  "$(q a.db "SELECT max(step) FROM sample_data WHERE job_id = 1")" "$steps"

"$G" cost --rate 0 "${JOB[@]}" >e1.txt 2>&1
check_eq "rate 0: exit 2" "$?" 2
check_match "rate 0: message" e1.txt "--rate 0: must be particle-steps per second > 0"
"$G" cost --set D=-1 >e2.txt 2>&1
check_eq "bad parameter: exit 2" "$?" 2
check_match "bad parameter: names it and its range" e2.txt "D = -1.*\[1, 100\]"
"$G" cost >e3.txt 2>&1
check_eq "no jobs: exit 2" "$?" 2
"$G" cost nothere.ini >e4.txt 2>&1
check_eq "missing job file: exit 2" "$?" 2
check_match "missing job file: named" e4.txt "nothere.ini"
check_eq "refusals: nothing written" "$(ls | grep -c '\.db')" 1
finish
