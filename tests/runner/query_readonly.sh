# query_readonly.sh: grainpress query stays read-only against attempts to
# write.  Each attempt below is refused with exit 2 and a message saying
# what was refused; the database file is byte-identical afterwards (sha256
# of the file and of its -wal), and no file an attempt names is created.
# Reading still works: SELECTs, views, CTEs, reporting pragmas.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_query_readonly
"$G" enqueue --db r.db "${SMALL[@]}" --set seed=1,2 >/dev/null 2>enq.log
check_eq "two jobs enqueued" "$(q r.db "SELECT count(*) FROM jobs")" 2
sqlite3 other.db "CREATE TABLE t(x); INSERT INTO t VALUES (1)"
digest() { cat r.db r.db-wal 2>/dev/null | sha256sum; }
before=$(digest)
other=$(sha256sum <other.db)

refused() { # NAME SQL MESSAGE_REGEX
  "$G" query --db r.db "$2" >"$1.out" 2>"$1.err"
  check_eq "$1: exit status 2" "$?" 2
  check_match "$1: the message says why" "$1.err" "$3"
  check_eq "$1: database byte-identical" "$(digest)" "$before"
  check_eq "$1: nothing printed on stdout" "$(wc -c <"$1.out")" 0
}

refused attach "ATTACH 'new.db' AS o" "read-only statements only: ATTACH new.db is refused"
check "attach: new.db not created" test ! -e new.db
refused attach_existing "ATTACH 'other.db' AS o" "ATTACH other.db is refused"
check_eq "attach_existing: other.db unchanged" "$(sha256sum <other.db)" "$other"
refused vacuum_into "VACUUM INTO 'copy.db'" "read-only statements only"
check "vacuum_into: copy.db not created" test ! -e copy.db
refused writable_schema "PRAGMA writable_schema = 1" "PRAGMA writable_schema = 1 is refused"
refused writable_schema_on "PRAGMA writable_schema = ON" "PRAGMA writable_schema = ON is refused"
refused load_extension "SELECT load_extension('./evil.so')" "load_extension\(\) is refused"
refused two_statements "SELECT 1; DELETE FROM jobs" "one statement at a time \(extra: +DELETE FROM jobs\)"
refused select_then_attach "SELECT 1; ATTACH 'new.db' AS o" "one statement at a time"
refused with_insert \
  "WITH x AS (SELECT 1) INSERT INTO events (job_id, at, event) SELECT 1, 0, 'x' FROM x" \
  "INSERT into events is refused"
refused with_delete "WITH x AS (SELECT 1) DELETE FROM jobs WHERE id IN x" "DELETE from jobs is refused"
refused update "UPDATE jobs SET state = 'done'" "UPDATE of jobs is refused"
refused schema_update "UPDATE sqlite_master SET sql = ''" "sqlite_master may not be modified|read-only"
refused temp_table "CREATE TEMP TABLE t AS SELECT * FROM jobs" "refused|read-only"
refused drop "DROP TABLE jobs" "refused|read-only"
refused query_only_off "PRAGMA query_only = 0" "PRAGMA query_only = 0 is refused"
refused user_version "PRAGMA user_version = 99" "PRAGMA user_version = 99 is refused"
refused journal "PRAGMA journal_mode = DELETE" "is refused"
refused begin "BEGIN IMMEDIATE" "a transaction is refused"
refused savepoint "SAVEPOINT a" "a savepoint is refused"
check "no new.db or copy.db anywhere" test ! -e new.db -a ! -e copy.db

# reading still works
"$G" query --db r.db --csv "SELECT count(*) AS n FROM jobs" >sel.out 2>sel.err
check_eq "SELECT works" "$(tail -1 sel.out)" 2
"$G" query --db r.db --csv "WITH RECURSIVE c(x) AS (SELECT 1 UNION ALL SELECT x + 1 FROM c
                            WHERE x < 3) SELECT sum(x) FROM c" >cte.out 2>&1
check_eq "a recursive CTE works" "$(tail -1 cte.out)" 6
"$G" query --db r.db --csv "SELECT count(*) FROM pragma_table_info('jobs') WHERE name = 'D'" >tv.out 2>&1
check_eq "a table-valued pragma works" "$(tail -1 tv.out)" 1
"$G" query --db r.db --csv "PRAGMA user_version" >uv.out 2>&1
check_match "PRAGMA user_version (reading) works" uv.out "^[0-9]+$"
"$G" query --db r.db "SELECT * FROM summary" >view.out 2>&1
check_eq "a view works" "$?" 0
check_eq "after all of it: database byte-identical" "$(digest)" "$before"
finish
