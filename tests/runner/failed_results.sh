# failed_results.sh: a job the engine stops part-way (an overlap past
# overlap_max) keeps what it had computed: its sample rows and their
# profiles, up to the step it failed at, bit for bit those of the same job
# run with the default limit; no summary (that is for done jobs).  The job
# fails within the worker's first heartbeat, so every row it has is written
# at the failure, none before.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_failed_results
JOB=(--set D=2 --set W=4 --set phi0=0.4 --set I=3 --set t_settle=1 --set s_max=6
     --set sample_ds=0.25)
"$G" enqueue --db ref.db "${JOB[@]}" >/dev/null 2>&1
"$G" work --db ref.db --until-empty 2>ref.log
check_eq "the reference runs to its end" "$(q ref.db "SELECT state FROM jobs WHERE id = 1")" done
peak=$(q ref.db "SELECT max(max_overlap) FROM sample_data WHERE job_id = 1")
check "its samples' largest overlap passes 1.2%" \
  [ "$(q ref.db "SELECT $peak > 0.012")" = 1 ]

"$G" enqueue --db f.db "${JOB[@]}" --set overlap_max=0.012 >/dev/null 2>&1
"$G" work --db f.db --until-empty 2>f.log
check_eq "the same job at overlap_max = 0.012 fails" \
  "$(q f.db "SELECT state, last_error LIKE '%overlap_max = 0.012%' FROM jobs WHERE id = 1")" \
  "failed|1"
at=$(q f.db "SELECT CAST(substr(last_error, 6, instr(last_error, ':') - 6) AS INTEGER)
             FROM jobs WHERE id = 1")
check "at a step of its own (the error says which)" [ "${at:-0}" -gt 0 ]
n=$(nrows f.db 1)
check_eq "it keeps the reference's sample rows before that step" "$n" \
  "$(q ref.db "SELECT count(*) FROM sample_data WHERE job_id = 1 AND step < $at")"
check "some of them" [ "$n" -ge 2 ]
check_eq "bit for bit (every column but the front's, which is final only in the reference)" \
  "$(q f.db "ATTACH 'ref.db' AS r; SELECT count(*) FROM sample_data a JOIN r.sample_data b
     ON a.step = b.step AND a.job_id = 1 AND b.job_id = 1
     WHERE a.sigma_p IS b.sigma_p AND a.max_overlap IS b.max_overlap AND a.s IS b.s
       AND a.n_contacts IS b.n_contacts AND a.ekin IS b.ekin")" "$n"
check_eq "and a profile for each of them" \
  "$(q f.db "SELECT count(DISTINCT step) FROM profile_data WHERE job_id = 1")" "$n"
check_eq "the reference's profiles, bit for bit" \
  "$(q f.db "ATTACH 'ref.db' AS r; SELECT count(*) FROM profile_data a JOIN r.profile_data b
     ON a.step = b.step AND a.k = b.k AND a.job_id = 1 AND b.job_id = 1
     WHERE NOT ($(diff_expr f.db profile_data))")" \
  "$(q f.db "SELECT count(*) FROM profile_data WHERE job_id = 1")"
check_eq "no summary" "$(q f.db "SELECT count(*) FROM summaries WHERE job_id = 1")" 0
check_eq "one failed event" "$(q f.db "SELECT count(*) FROM events WHERE event = 'failed'")" 1
finish
