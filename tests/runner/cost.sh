# cost.sh: `grainpress cost` sizes jobs before they run.
#   1. Its step count is the step the real run ends at, and particle-steps
#      = N x steps; hours = particle-steps / rate / 3600.
#   2. Bad input (a rate <= 0, a bad parameter, no jobs) exits 2 with the
#      value named, and no database or file is created.
#   3. cost --db: a done job's row has the steps it took (the full travel
#      here), its worker hours from the events, and the model's hours at
#      --rate; the database is only read.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_cost
JOB=("${SMALL[@]}" --set s_max=2)
"$G" cost --rate 1e6 "${JOB[@]}" >cost.txt 2>cost.err
check_eq "cost: exit status" "$?" 0
read -r D W phi0 I N steps X ps stop pstop hours rest < <(sed -n 2p cost.txt)
check_eq "cost: D of the job" "$D" 2
check "cost: N > 0" [ "${N:-0}" -gt 0 ]
check_eq "cost: particle-steps = N x steps" \
  "$(awk -v n="$N" -v s="$steps" -v p="$ps" 'BEGIN { print (n * s / p > 0.999 && n * s / p < 1.001) }')" 1
check_eq "cost: no L_stop: the expected stop is s_max" "$stop" "$steps"
check_eq "cost: hours = particle-steps / rate / 3600" \
  "$(awk -v p="$ps" -v h="$hours" 'BEGIN { r = p / 1e6 / 3600 / h; print (r > 0.99 && r < 1.01) }')" 1
# with L_stop the stop comes first, at the travel (L_stop + 0.25 + 0.225 D^2) (1 - phi0) / phi0,
# and an implicit_damping step weighs 2.4 explicit ones, or runs at --implicit-rate
"$G" cost --rate 1e6 --set D=5 --set W=5 --set phi0=0.5 --set I=0.01 --set L_stop=30 \
  --set dt=1e-4 --set t_settle=10 >stop.txt 2>&1
read -r _ _ _ _ sN ssteps _ _ sstop spstop shours _ < <(sed -n 2p stop.txt)
check_eq "cost: L_stop: the expected stop" "$sstop" \
  "$(awk 'BEGIN { printf "%d", 1e5 + (30 + 0.25 + 0.225 * 25) / (0.01 * 5 ^ 1.5 * 1e-4) + 0.5 }')"
check "cost: L_stop: before s_max" [ "$sstop" -lt "$ssteps" ]
"$G" cost --rate 1e6 --set D=5 --set W=5 --set phi0=0.5 --set I=0.01 --set L_stop=30 \
  --set t_settle=10 --set integrator=implicit_damping >imp.txt 2>&1
read -r _ _ _ _ iN _ _ _ istop ipstop ihours _ < <(sed -n 2p imp.txt)
check_eq "cost: implicit_damping: hours = 2.4 x its particle-steps / rate" \
  "$(awk -v p="$ipstop" -v h="$ihours" 'BEGIN { r = 2.4 * p / 1e6 / 3600 / h; print (r > 0.99 && r < 1.01) }')" 1
"$G" cost --rate 1e6 --implicit-rate 2e5 --set D=5 --set W=5 --set phi0=0.5 --set I=0.01 \
  --set L_stop=30 --set t_settle=10 --set integrator=implicit_damping >imp2.txt 2>&1
read -r _ _ _ _ _ _ _ _ _ i2pstop i2hours _ < <(sed -n 2p imp2.txt)
check_eq "cost: --implicit-rate: implicit hours = its particle-steps / RI" \
  "$(awk -v p="$i2pstop" -v h="$i2hours" 'BEGIN { r = p / 2e5 / 3600 / h; print (r > 0.99 && r < 1.01) }')" 1
check_match "cost: --implicit-rate: the total names it" imp2.txt "(implicit_damping 2e\+05)"
"$G" cost --rate 1e6 --implicit-rate 2e5 "${JOB[@]}" >exp2.txt 2>&1
check_eq "cost: --implicit-rate: an explicit job still at --rate" \
  "$(sed -n 2p exp2.txt | awk '{ print $11 }')" "$hours"
# at I >= 1 no plug of 2 D forms: an L_stop job is expected to run to s_max
"$G" cost --set D=5 --set W=5 --set phi0=0.5 --set I=1 --set L_stop=30 --set t_settle=10 \
  --set s_max=40 >inert.txt 2>&1
read -r _ _ _ _ _ insteps _ _ instop _ < <(sed -n 2p inert.txt)
check_eq "cost: I >= 1: the expected stop is s_max" "$instop" "$insteps"
check_match "cost: a total line" cost.txt "^total 1 job\(s\): "
check "cost: no database created" [ ! -e grainpress.db ]
"$G" run --db a.db "${JOB[@]}" >run.log 2>&1
check_eq "the job ran" "$?" 0
check_eq "cost: steps = the step the run ended at" \
  "$(q a.db "SELECT max(step) FROM sample_data WHERE job_id = 1")" "$steps"

"$G" cost --db a.db --rate 1e6 >db.txt 2>db.err
check_eq "cost --db: exit status" "$?" 0
read -r job sweep integ dN dfull dstop dtaken dpct dhours drate mh ratio < <(sed -n 2p db.txt)
check_eq "cost --db: the done job" "$job" 1
check_eq "cost --db: its grains" "$dN" "$N"
check_eq "cost --db: steps to s_max, as cost predicts" "$dfull" "$steps"
check_eq "cost --db: its expected stop: s_max" "$dstop" "$steps"
check_eq "cost --db: the steps it took" "$dtaken" "$steps"
check_eq "cost --db: all of the travel" "$dpct" "100.0"
secs=$(q a.db "WITH c AS (SELECT at FROM events WHERE job_id = 1 AND event = 'claimed'),
  f AS (SELECT at FROM events WHERE job_id = 1 AND event = 'finished')
  SELECT (SELECT at FROM f) - (SELECT at FROM c)")
check_eq "cost --db: worker hours = claim to finish" \
  "$(awk -v s="$secs" -v h="$dhours" 'BEGIN { print (h > 0 && (s / 3600 / h > 0.99 && s / 3600 / h < 1.01)) }')" 1
check_eq "cost --db: model hours as cost --rate" \
  "$(awk -v a="$mh" -v b="$hours" 'BEGIN { print (a / b > 0.99 && a / b < 1.01) }')" 1
check_match "cost --db: a total line" db.txt "^total 1 done job\(s\): "
"$G" cost --db a.db "${JOB[@]}" >e5.txt 2>&1
check_eq "cost --db with jobs: exit 2" "$?" 2
check_match "cost --db with jobs: says so" e5.txt "not both"
"$G" cost --db nothere.db >e6.txt 2>&1
check_eq "cost --db, no database: exit 3" "$?" 3
check "cost --db, no database: none created" [ ! -e nothere.db ]

"$G" cost --rate 0 "${JOB[@]}" >e1.txt 2>&1
check_eq "rate 0: exit 2" "$?" 2
check_match "rate 0: message" e1.txt "--rate 0: must be particle-steps per second > 0"
"$G" cost --rate 1e6 --implicit-rate -3 "${JOB[@]}" >e7.txt 2>&1
check_eq "implicit rate -3: exit 2" "$?" 2
check_match "implicit rate -3: message" e7.txt "--implicit-rate -3: must be particle-steps per second > 0"
"$G" cost --implicit-rate 1e6 "${JOB[@]}" >e8.txt 2>&1
check_eq "implicit rate without --rate: exit 2" "$?" 2
check_match "implicit rate without --rate: says so" e8.txt "--implicit-rate needs --rate"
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
