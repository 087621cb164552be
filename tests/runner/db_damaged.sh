# db_damaged.sh: a database that is damaged or not ours is refused, and left
# as it is.  Each of
#   trunc    the file cut to half its size;
#   garbage  random bytes over its last pages (sample rows, which a claim
#            never reads: only the worker's PRAGMA quick_check at start sees
#            them);
#   notsql   a text file;
#   foreign  an SQLite database of another program (a table, user_version 0);
#   newer    a grainpress database of schema version 99;
#   rofile   a good database whose file is read-only (0444);
#   rodir    a good database in a read-only directory (0555)
# against status, work, enqueue, query, show, cancel and retry: exit 3 (not
# ours or damaged) or 4 (cannot be written/read: a file-system matter), a
# message naming the file, the file byte-identical afterwards, and no job
# started (no run directory).  The one exception: query and show read a
# read-only file in a writable directory (exit 0, nothing written).
# As root, permissions do not bind: the read-only cases then run grainpress
# as the user nobody (setpriv), with a copy of the binary and those two
# databases in a temporary folder of their own that nobody can reach (the
# build tree may sit under a folder others cannot enter, such as a 0700
# home or mktemp -d); the test fails, never skips, if it cannot.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_db_damaged
JOB=("${SMALL[@]}" --set s_max=1)
"$G" enqueue --db good.db "${JOB[@]}" --set seed=1,2,3 >/dev/null 2>enq.log
# 300 sample rows of job 1 (as a half-run job has), then a checkpointed file
q good.db "WITH RECURSIVE k(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM k WHERE i < 300)
           INSERT INTO sample_data (job_id, step, idx, t, s, final)
           SELECT 1, i, i - 1, i * 1e-3, i * 1e-2, 0 FROM k; PRAGMA wal_checkpoint(TRUNCATE);"
size=$(stat -c %s good.db)
pages=$((size / 4096))
check "the good database has enough pages to damage ($pages)" test "$pages" -ge 8

mkdir -p cases
head -c $((size / 2)) good.db >cases/trunc.db
cp good.db cases/garbage.db
dd if=/dev/urandom of=cases/garbage.db bs=4096 seek=$((pages - 3)) count=3 conv=notrunc 2>/dev/null
printf 'name,value\nD,2\nthis is a CSV file, not a database\n' >cases/notsql.db
sqlite3 cases/foreign.db "CREATE TABLE measurements (t REAL, v REAL); INSERT INTO measurements VALUES (1, 2)"
cp good.db cases/newer.db
q cases/newer.db "PRAGMA user_version = 99"
AS=()
RO=. # where the read-only cases' databases are, and GR the binary that reads them
GR=$G
if [ "$(id -u)" = 0 ]; then
  if command -v setpriv >/dev/null; then
    AS=(setpriv --reuid=65534 --regid=65534 --clear-groups)
    # A folder uid 65534 can reach: under TMPDIR if it can, else under /tmp.
    for t in "${TMPDIR:-/tmp}" /tmp; do
      RO=$(mktemp -d "$t/grainpress-db_damaged.XXXXXX") || continue
      chmod 0755 "$RO"
      "${AS[@]}" test -x "$RO" && break
      rmdir "$RO"
      RO=
    done
    if [ -n "$RO" ]; then
      on_exit "chmod -R u+w '$RO'; rm -rf '$RO'"
      GR=$RO/grainpress
      cp "$G" "$GR" && chmod 0755 "$GR"
      say "note: running as root: the read-only cases run as uid 65534 (setpriv), in $RO"
    else
      say "FAIL running as root: no temporary folder that uid 65534 can reach (TMPDIR, /tmp)"
      FAILS=$((FAILS + 1))
      RO=.
    fi
  else
    say "FAIL running as root without setpriv: the read-only cases cannot be checked"
    FAILS=$((FAILS + 1))
  fi
fi
mkdir -p "$RO/rofile" "$RO/rodir"
cp good.db "$RO/rofile/r.db"
cp good.db "$RO/rodir/r.db"
chmod 0444 "$RO/rofile/r.db"
chmod 0555 "$RO/rodir"
[ ${#AS[@]} -gt 0 ] && chown 65534 "$RO/rofile" # nobody may write the directory, not the file

one() { # NAME DB CODES PREFIX... -- ARGS...: run one command against DB
  # (the read-only cases, whose PREFIX is AS, as that user, from RO)
  local name=$1 db=$2 codes=$3
  shift 3
  local pre=()
  while [ "$1" != -- ]; do pre+=("$1"); shift; done
  shift
  local before after rc g=$G dir=.
  case $db in ro*) g=$GR dir=$RO ;; esac
  before=$(sha256sum <"$dir/$db")
  (cd "$dir" && "${pre[@]}" "$g" "$1" --db "$db" "${@:2}") >"$name.out" 2>"$name.err"
  rc=$?
  after=$(sha256sum <"$dir/$db")
  check "$name: exit status $rc is one of $codes" test "${codes/$rc/}" != "$codes"
    if [ "$rc" != 0 ]; then
    check_match "$name: the message names the file" "$name.err" "database ([^ ]*/)?${db//./\\.}"
  fi
  check_eq "$name: the file is byte-identical" "$after" "$before"
}

for db in cases/trunc.db cases/garbage.db cases/notsql.db cases/foreign.db cases/newer.db \
          rofile/r.db rodir/r.db; do
  case $db in
    rofile/*) name=rofile; pre=("${AS[@]}") ;;
    rodir/*) name=rodir; pre=("${AS[@]}") ;;
    *) name=$(basename "$db" .db); pre=() ;;
  esac
  case $name in
    ro*) codes="4" rcodes="4" ;;
    *) codes="3" rcodes="3 4" ;;
  esac
  # a read-only file in a writable directory can still be read
  [ $name = rofile ] && rcodes="0"
  one "$name work" "$db" "$codes" "${pre[@]}" -- work --until-empty --lease 2
  one "$name enqueue" "$db" "$codes" "${pre[@]}" -- enqueue "${JOB[@]}" --set seed=9
  one "$name status" "$db" "$codes" "${pre[@]}" -- status
  one "$name cancel" "$db" "$codes" "${pre[@]}" -- cancel 2
  one "$name retry" "$db" "$codes" "${pre[@]}" -- retry 2
  # readers: the damage may only show once a page is read
  one "$name query" "$db" "$rcodes" "${pre[@]}" -- query "SELECT count(*), sum(s) FROM sample_data"
  one "$name show" "$db" "$rcodes" "${pre[@]}" -- show 1
  dir=${db%.db}.runs
  case $db in ro*) dir=$RO/$dir ;; esac
  check "$name: no job started (no $dir)" test ! -e "$dir"
done
check_match "garbage: the worker names the damage" "garbage work.err" "damaged \(PRAGMA quick_check"
check_match "newer: the message says so" "newer work.err" "schema version 99 is newer than this grainpress"
check_match "foreign: the message says so" "foreign enqueue.err" "an SQLite database of another program"
check_match "rofile: the message says read-only" "rofile work.err" "read-only"
check_match "rodir: the message says read-only" "rodir work.err" "read-only|not writable"
chmod 0755 "$RO/rodir"
finish
