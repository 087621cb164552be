# ingest.sh: the pattern for a database on a network filesystem, without a
# cluster: GP_TEST_FSTYPE=0x6969 makes grainpress take this disk for NFS.
# There the database never uses WAL, a worker on it is refused with the
# reason, and `grainpress slurm` assigns the queued jobs to one task file
# per array task; the batch script, run here by bash as the array tasks
# would run it, works each task file with the ordinary worker; `grainpress
# ingest` loads the results into the main database: equal, in SQL, to a
# direct run of the same jobs; running it again changes nothing; a job not
# finished in its file is left for a later ingest; a file that is not a
# task file of this database is refused.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_ingest
JOB=("${SMALL[@]}" --set s_max=3)

mkdir ref && (cd ref && "$G" enqueue --db ref.db "${JOB[@]}" --set seed=1,2,3,4 >/dev/null 2>&1 &&
  "$G" work --db ref.db --until-empty 2>ref.log)
check_eq "reference: 4 jobs done by a direct run" \
  "$(q ref/ref.db "SELECT count(*) FROM jobs WHERE state = 'done'")" 4

export GP_TEST_FSTYPE=0x6969
# A WAL database (made on a local disk) found on NFS: not opened while a
# -wal file says someone has it open; read-only: asked to switch it first;
# read-write: switched to the rollback journal.
cp ref/ref.db wal.db
check_eq "a copy of a WAL database" "$(GP_TEST_FSTYPE= q wal.db "PRAGMA journal_mode")" wal
: >wal.db-wal
"$G" status --db wal.db >/dev/null 2>walopen.err
check_eq "on NFS, a WAL database with a -wal file: refused (exit 3)" "$?" 3
check_match "saying why" walopen.err "wal.db is in WAL mode on a network filesystem \(nfs\) and wal.db-wal exists"
rm wal.db-wal
"$G" query --db wal.db "SELECT 1" >/dev/null 2>walro.err
check_eq "read-only: refused until switched (exit 3)" "$?" 3
check_match "with the command that switches it" walro.err "open it read-write once.*grainpress status --db wal.db"
"$G" status --db wal.db >/dev/null 2>&1
check_eq "read-write open: switched to the rollback journal" "$(q wal.db "PRAGMA journal_mode")" delete
check_eq "and still readable" "$("$G" query --db wal.db --csv "SELECT count(*) FROM summaries" 2>&1 | tail -1)" 4
"$G" enqueue --db m.db "${JOB[@]}" --set seed=1,2,3 >/dev/null 2>&1
check_eq "on NFS: the database uses the rollback journal, not WAL" "$(q m.db "PRAGMA journal_mode")" delete
check "no -wal file next to it" test ! -e m.db-wal

"$G" work --db m.db --until-empty 2>work.err
check_eq "on NFS: a worker on the main database is refused (exit 2)" "$?" 2
check_match "with the reason and the way out" work.err \
  "m.db is on a network filesystem \\(nfs, statfs f_type 0x6969\\).*grainpress slurm --assign.*grainpress ingest"
check_eq "nothing was claimed" "$(q m.db "SELECT group_concat(state) FROM jobs")" "queued,queued,queued"

"$G" slurm --db m.db --tasks 2 >script.out 2>slurm.err
check_eq "slurm exit status" "$?" 0
check_match "slurm says it assigns because of NFS" slurm.err "network filesystem \\(nfs.*--assign"
S=$(cat script.out)
check_eq "the script is the batch's" "$S" "$PWD/m.runs/batch1.sbatch"
check "two task files next to the job directories" test -s m.runs/batch1-task0.db -a -s m.runs/batch1-task1.db
check_eq "round robin: jobs 1, 3 to task 0, job 2 to task 1" \
  "$(q m.runs/batch1-task0.db "SELECT group_concat(id) FROM jobs")/$(q m.runs/batch1-task1.db "SELECT group_concat(id) FROM jobs")" "1,3/2"
check_eq "task files: application_id GPT1, rollback journal" \
  "$(q m.runs/batch1-task0.db "PRAGMA application_id")/$(q m.runs/batch1-task0.db "PRAGMA journal_mode")" \
  "$((0x47505431))/delete"
check_eq "assigned jobs are held in the main database (running, no lease)" \
  "$(q m.db "SELECT group_concat(state || ' ' || worker || ' ' || coalesce(lease_expires, '-'), '; ') FROM jobs")" \
  "running assigned:batch1-task0.db -; running assigned:batch1-task1.db -; running assigned:batch1-task0.db -"
check_match "each task works its own file" "$S" \
  '^db=.*/m\.runs/batch1-task\$\{SLURM_ARRAY_TASK_ID:\?not an array task\}\.db$'
"$G" slurm --db m.db --tasks 2 >/dev/null 2>again.err
check_eq "nothing left to assign: exit 2" "$?" 2
check_match "and it says so" again.err "no queued jobs to assign"

# The array tasks, as Slurm would start them.
for k in 0 1; do
  SLURM_ARRAY_JOB_ID=900 SLURM_ARRAY_TASK_ID=$k SLURM_RESTART_COUNT=0 bash "$S" 2>task$k.log &
done
wait
check_eq "both tasks' workers finished their jobs" \
  "$(q m.runs/batch1-task0.db "SELECT group_concat(state) FROM jobs")/$(q m.runs/batch1-task1.db "SELECT group_concat(state) FROM jobs")" \
  "done,done/done"
check_eq "nothing in the main database before ingest" "$(q m.db "SELECT count(*) FROM summaries")" 0

"$G" ingest --db m.db 2>ingest1.err
check_eq "ingest exit status" "$?" 0
check_match "ingest counts" ingest1.err "2 file\\(s\\) into m.db: 3 done and 0 failed job\\(s\\) loaded, 0 in already"
sqlite3 m.db .dump >dump1.sql
"$G" ingest --db m.db 2>ingest2.err
sqlite3 m.db .dump >dump2.sql
check "ingest again: the database is unchanged (.dump)" cmp -s dump1.sql dump2.sql
check_match "ingest again: all in already" ingest2.err "0 done and 0 failed job\\(s\\) loaded, 3 in already"
check_eq "all done in the main database" "$(q m.db "SELECT group_concat(state) FROM jobs")" "done,done,done"
for id in 1 2 3; do
  check "job $id: samples, profiles, summary equal to the direct run" same_results m.db $id ref/ref.db $id
done
check_eq "the job rows came along (times, attempts, progress)" \
  "$(q m.db "ATTACH 'm.runs/batch1-task1.db' AS t; SELECT count(*) FROM jobs a JOIN t.jobs b USING (id)
     WHERE a.finished_at IS b.finished_at AND a.started_at IS b.started_at AND a.attempts = b.attempts
     AND a.progress_step IS b.progress_step AND a.worker IS NULL AND a.state = 'done'")" 1
check_eq "events came along: claimed by array task workers, ingested" \
  "$(q m.db "SELECT group_concat(event, ' ') FROM (SELECT event FROM events WHERE job_id = 2
     AND event != 'note' ORDER BY id)")" \
  "enqueued assigned claimed finished ingested"
check_match "worker ids carry host, array job, task, restarts" <(q m.db "SELECT worker FROM events WHERE event = 'claimed'") \
  "^$(hostname):[0-9]+:slurm-900_[01]\\.r0\$"

# A job not finished in its file: left, then taken by a later ingest.
"$G" enqueue --db m.db "${JOB[@]}" --set seed=4 >/dev/null 2>&1
"$G" slurm --db m.db --tasks 3 >script2.out 2>/dev/null
check_eq "second batch: one task for the one queued job" "$(cat script2.out)" "$PWD/m.runs/batch2.sbatch"
"$G" ingest --db m.db 2>ingest3.err
check_match "ingest lists the unfinished job" ingest3.err "batch2-task0.db: 0 done loaded.* 1 unfinished \\(job 4\\)"
check_eq "and leaves it assigned" "$(q m.db "SELECT state FROM jobs WHERE id = 4")" running
SLURM_ARRAY_JOB_ID=901 SLURM_ARRAY_TASK_ID=0 bash m.runs/batch2.sbatch 2>task2.log
"$G" ingest --db m.db 2>ingest4.err
check_match "a later ingest takes it" ingest4.err "3 file\\(s\\) into m.db: 1 done and 0 failed job\\(s\\) loaded, 3 in already"
check "job 4: equal to the direct run" same_results m.db 4 ref/ref.db 4

"$G" ingest --db m.db ref/ref.db 2>bad.err
check_eq "a database that is not a task file: exit 2" "$?" 2
check_match "named in the message" bad.err "ref/ref.db is not a grainpress task file"
unset GP_TEST_FSTYPE
cp m.runs/batch1-task0.db other-task.db
"$G" enqueue --db other.db "${JOB[@]}" --set seed=7 >/dev/null 2>&1
"$G" ingest --db other.db other-task.db 2>other.err
check_eq "a task file of another database: exit 2" "$?" 2
check_match "refused by the job's parameters" other.err "job 1 has parameters hash [0-9a-f]+, job 1 of other.db has [0-9a-f]+"
finish
