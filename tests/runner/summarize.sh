# summarize.sh: `grainpress summarize` recomputes done jobs' summaries from
# their stored rows (new analysis methods applied to old runs).
#   1. On a job this build ran, the recomputed samples, profiles and summary
#      are bitwise those the worker wrote (compared in SQL).
#   2. A tampered summary and tampered sample fronts are rewritten to the
#      worker's values, and an event 'summarized' is logged.
#   3. Bad usage, an unknown job, a queued job, missing profile rows, a
#      missing database: non-zero exit with a message naming the job or
#      file, and the database's contents unchanged.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_summarize
dump() { sqlite3 "$1" .dump | md5sum; }

"$G" run --db a.db "${SMALL[@]}" --set s_max=6 >run.log 2>&1
check_eq "the job ran" "$?" 0
cp a.db b.db

# ---- 1. recomputed = written ----
"$G" summarize --db b.db --all >sum.log 2>&1
check_eq "summarize --all: exit status" "$?" 0
check_match "summarize prints the job" sum.log "^job 1: [0-9]+ samples, nu_m"
check "recomputed rows bitwise equal to the worker's" same_results a.db 1 b.db 1
check_eq "a 'summarized' event" \
  "$(q b.db "SELECT count(*) FROM events WHERE job_id = 1 AND event = 'summarized'")" 1

# ---- 2. tampered values are rewritten ----
q b.db "UPDATE summaries SET Ky = 123, theta_deg = NULL, note = 'x';
        UPDATE sample_data SET L = -5, front_ok = 0, L_direct = 99;"
"$G" summarize --db b.db 1 >sum2.log 2>&1
check_eq "summarize 1: exit status" "$?" 0
check "tampered rows restored" same_results a.db 1 b.db 1

# ---- 3. refusals leave the database as it was ----
"$G" enqueue --db b.db "${SMALL[@]}" --set s_max=7 >/dev/null 2>&1
before=$(dump b.db)
"$G" summarize --db b.db >e1.log 2>&1
check_eq "no ids: usage error" "$?" 2
check_match "no ids: message" e1.log "give job ids or --all"
"$G" summarize --db b.db --all 1 >e2.log 2>&1
check_eq "ids and --all: usage error" "$?" 2
"$G" summarize --db b.db x1 >e3.log 2>&1
check_eq "bad id: usage error" "$?" 2
check_match "bad id: message" e3.log "job id x1: must be an integer >= 1"
"$G" summarize --db b.db 99 >e4.log 2>&1
check_eq "unknown job: exit 2" "$?" 2
check_match "unknown job: message" e4.log "job 99: no such job"
"$G" summarize --db b.db 2 >e5.log 2>&1
check_eq "queued job: exit 2" "$?" 2
check_match "queued job: message" e5.log "job 2 is queued: only done jobs have a summary"
check_eq "refusals: database unchanged" "$(dump b.db)" "$before"
q b.db "DELETE FROM profile_data WHERE job_id = 1 AND step = (SELECT max(step) FROM sample_data
        WHERE job_id = 1) AND k = 3"
before=$(dump b.db)
"$G" summarize --db b.db 1 >e6.log 2>&1
rc=$?
check "missing profile bin: non-zero exit" [ "$rc" -ne 0 ]
check_match "missing profile bin: message" e6.log "job 1 step [0-9]+: profile bin 3 missing"
check_eq "missing profile bin: database unchanged" "$(dump b.db)" "$before"
"$G" summarize --db nothere.db --all >e7.log 2>&1
check "missing database: non-zero exit" [ "$?" -ne 0 ]
check_match "missing database: message names it" e7.log "nothere.db"
check "missing database: not created" [ ! -e nothere.db ]
finish
