# walls.sh: the walls' own sliding friction (mu_t_wall, mu_t_piston) through
# the runner, on tiny real jobs.
#   1. Identity: the hashes of default jobs are the ones they had before
#      the parameters existed (read off the code of before: a default job,
#      a D = 2 one, an implicit_damping one); a wall set to mu_t is the job
#      not set; a set wall is in the canonical form and the jobs table
#      (NULL when not set), and show says which is which.
#   2. Bad values: out of range, NaN, in a job file: exit 2, the field and
#      the range named, nothing written.
#   3. Default jobs run bitwise as before: a small job's every sample's
#      kinetic energy and its predicted sigma_T, with both integrators, are
#      the numbers the code of before printed.
#   4. A smoke job with mu_t_wall = 0.1 through the real queue (enqueue, a
#      worker): its samples and summary have the mobilised friction, the
#      plates' at most 0.1 and fully mobilised, the piston's at most 0.4;
#      summarize gives the same row back.
#   5. Slurm task files carry the walls: a job assigned to a task file keeps
#      mu_t_wall there, is worked there and ingested with its summary.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_walls

# 1. identity
"$G" enqueue --db h.db --set D=5 >ids.txt 2>/dev/null
"$G" enqueue --db h.db --set D=2 --set W=5 --set phi0=0.5 --set I=0.1 --set s_max=10 >>ids.txt 2>/dev/null
"$G" enqueue --db h.db --set integrator=implicit_damping >>ids.txt 2>/dev/null
check_eq "three default jobs: their hashes of before" \
  "$(q h.db "SELECT group_concat(hash, ' ') FROM (SELECT hash FROM jobs ORDER BY id)")" \
  "b6a6f406f8603c26 dad5fdfe129ca096 e13b9d70795a5652"
check_eq "no wall friction in their canonical form" \
  "$(q h.db "SELECT count(*) FROM jobs WHERE canonical LIKE '%mu_t_wall%' OR canonical LIKE '%mu_t_piston%'")" 0
"$G" enqueue --db h.db --set D=5 --set mu_t_wall=0.4 --set mu_t_piston=0.4 >same.out 2>same.err
check_eq "walls set to mu_t: the default job, not a new one" "$(cat same.out)" ""
check_match "... found as job 1" same.err "job 1 already present"
"$G" enqueue --db h.db --set D=5 --set mu_t_wall=0.1 >set.out 2>/dev/null
"$G" enqueue --db h.db --set D=5 --set mu_t_piston=0 >>set.out 2>/dev/null
check_eq "a set wall is a new job (0 included: frictionless)" "$(tr '\n' ' ' <set.out)" "4 5 "
check_match "in the canonical form" <(q h.db "SELECT canonical FROM jobs WHERE id = 4") \
  ';mu_r_wall=1;mu_t_wall=0.10000000000000001;skin='
check_eq "the jobs table: the set value, NULL when not set" \
  "$(q h.db "SELECT quote(mu_t_wall) || ' ' || quote(mu_t_piston) FROM jobs WHERE id IN (1, 4, 5) ORDER BY id" | tr '\n' ,)" \
  "NULL NULL,0.1 NULL,NULL 0.0,"
"$G" show --db h.db 4 >show.txt
check_match "show: the set one" show.txt '^  mu_t_wall +0\.10000000000000001$'
check_match "show: the other with its value and source" show.txt '^  mu_t_piston +0\.40000000000000002 \(not set: mu_t\)$'

# 2. bad values
for v in 11 -0.1 nan; do
  "$G" enqueue --db bad.db --set mu_t_wall=$v >/dev/null 2>bad.err
  check_eq "mu_t_wall = $v: exit 2" "$?" 2
  check_match "... naming the field and the range" bad.err "mu_t_wall = $v: (not a number; )?must be in \\[0, 10\\]"
done
printf '[job]\nD = 5\nmu_t_piston = 12\n' >bad.ini
"$G" enqueue --db bad.db bad.ini >/dev/null 2>bad.err
check_eq "a job file with mu_t_piston = 12: exit 2" "$?" 2
check_match "... with its line" bad.err "bad.ini line 3: mu_t_piston = 12: must be in \\[0, 10\\]"
check "nothing written (no database made)" test ! -e bad.db

# 3. default jobs bitwise as before
JOB=("${SMALL[@]}" --set s_max=4)
"$G" enqueue --db b.db "${JOB[@]}" >/dev/null 2>&1
"$G" enqueue --db b.db "${JOB[@]}" --set integrator=implicit_damping >/dev/null 2>&1
"$G" work --db b.db --until-empty 2>b.log
ekin() { q b.db "SELECT group_concat(printf('%.17g', ekin), ' ') FROM (SELECT ekin FROM sample_data WHERE job_id = $1 ORDER BY step)"; }
check_eq "the small job: its hash of before" "$(q b.db "SELECT hash FROM jobs WHERE id = 1")" b645d720cfb658ff
check_eq "... every sample's kinetic energy as before" "$(ekin 1)" \
  "4.859597525829803 6.077680888270406 3.778883538265844 4.996489086156335 4.728976989863113 8.122136175128975 8.68627575792958 9.888853389165287 10.00820836750871 10.00988999792973"
check_eq "... its predicted sigma_T as before" \
  "$(q b.db "SELECT printf('%.17g', sigmaT_pred) FROM summaries WHERE job_id = 1")" 2.351228263539114
check_eq "implicit_damping: its hash of before" "$(q b.db "SELECT hash FROM jobs WHERE id = 2")" 6f5a9320fc96f4b9
check_eq "... every sample's kinetic energy as before" "$(ekin 2)" \
  "4.853401665900287 5.842735095826175 4.118626466887986 4.753266908448122 6.267413940878989 6.667436524949306 8.399924512522932 10.76231175799206 12.6565760603271"

# 4. a smoke job with smooth plates through the real queue
WJOB=(--set D=2 --set W=3 --set phi0=0.5 --set I=0.3 --set t_settle=1 --set s_max=12)
"$G" enqueue --db s.db "${WJOB[@]}" --set mu_t_wall=0.1 --set sweep=smooth >/dev/null 2>&1
"$G" work --db s.db --until-empty 2>s.log
check_eq "the job is done" "$(q s.db "SELECT state FROM jobs")" done
check_eq "the summary view: the walls in force" \
  "$(q s.db "SELECT mu_t || ' ' || mu_t_wall || ' ' || mu_t_piston FROM summary")" "0.4 0.1 0.4"
check_eq "the summary has the plates' mobilised friction, fully mobilised in the plug" \
  "$(q s.db "SELECT n_mob >= 3 AND mu_mob_plates > 0.09 AND mu_mob_plates <= 0.1 + 1e-9 FROM summary")" 1
check_eq "... and the piston's, at most its friction" \
  "$(q s.db "SELECT n_mob_piston >= 3 AND mu_mob_piston > 0 AND mu_mob_piston <= 0.4 + 1e-9 FROM summary")" 1
check_eq "samples: the plates never past the cap, only where the bed spans the gap" \
  "$(q s.db "SELECT count(*) FROM samples WHERE mu_mob_plates > 0.1 + 1e-9 OR (mu_mob_plates IS NOT NULL AND L_top IS NULL)")" 0
check_eq "samples: some have both" \
  "$(q s.db "SELECT count(*) > 3 FROM samples WHERE mu_mob_plates IS NOT NULL AND mu_mob_piston IS NOT NULL")" 1
cp s.db s2.db
"$G" summarize --db s2.db 1 >/dev/null 2>&1
check "summarize: the same summary and samples back" same_results s.db 1 s2.db 1

# 5. task files
export GP_TEST_FSTYPE=0x6969
"$G" enqueue --db m.db "${WJOB[@]}" --set mu_t_wall=0.1 --set sweep=smooth >/dev/null 2>&1
"$G" slurm --db m.db --tasks 1 >script.out 2>slurm.err
check_eq "slurm assigned the job" "$?" 0
check_eq "the task file's job has the walls" \
  "$(q m.runs/batch1-task0.db "SELECT quote(mu_t_wall) || ' ' || quote(mu_t_piston) FROM jobs")" "0.1 NULL"
SLURM_ARRAY_JOB_ID=900 SLURM_ARRAY_TASK_ID=0 SLURM_RESTART_COUNT=0 bash "$(cat script.out)" 2>task.log
"$G" ingest --db m.db 2>ingest.err
check_eq "ingested: done" "$(q m.db "SELECT state FROM jobs")" done
check_eq "... the job of the direct run (its hash)" "$(q m.db "SELECT hash FROM jobs")" \
  "$(q s.db "SELECT hash FROM jobs")"
unset GP_TEST_FSTYPE
check "the same results as the direct run" same_results m.db 1 s.db 1
finish
