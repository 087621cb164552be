# long_lib.sh: the comparison of the "long" tests (sourced after lib.sh):
# a fresh run of a job against a committed database's run of the same job
# (found by its parameter hash) and against the spread of that database's
# seeds.
#   long_run DB SET_ARGS...      enqueue the job into DB and run it to its end
#   long_ref DB REF              the id of REF's done run of DB's job 1
#   within DESCRIPTION SQL_NEW SQL_REF rel|abs TOL
#                                SQL_NEW on $NEW (the fresh database) and
#                                SQL_REF on $REF differ by at most TOL
#                                (relative or absolute): one check
#   within_columns REF_ID NAME:TOL...
#                                each summary column NAME of $NEW's job 1 and
#                                of $REF's job REF_ID within TOL (absolute)
#   within_sigma_p REF_ID TOL S...
#                                sigma_n^p at the sample nearest each travel S,
#                                $NEW's job 1 against $REF's REF_ID, within
#                                TOL (relative)
#   within_seeds DESCRIPTION SQL_NEW SQL_SEEDS K FLOOR
#                                SQL_NEW's value lies within mean +- max(K std,
#                                FLOOR) of the values SQL_SEEDS gives on $REF
#                                (one row per seed; at least 2): one check
long_run() {
  local db=$1
  shift
  "$G" enqueue --db "$db" "$@" >/dev/null 2>&1
  "$G" work --db "$db" --until-empty >work.log 2>&1
  check_eq "the job ran" "$?" 0
}
long_ref() {
  local hash
  hash=$(q "$1" "SELECT hash FROM jobs WHERE id = 1")
  q "$2" "SELECT id FROM jobs WHERE hash = '$hash' AND state = 'done'"
}
within() {
  local a b
  a=$(q "$NEW" "$2")
  b=$(q "$REF" "$3")
  check_eq "$1: $a against $b (${4} ${5})" \
    "$(awk -v a="$a" -v b="$b" -v k="$4" -v t="$5" 'BEGIN {
        if (a == "" || b == "") { print 0; exit }
        d = a - b; if (d < 0) d = -d; if (k == "rel") d = d / (b < 0 ? -b : b);
        print (d <= t) }')" 1
}
within_seeds() {
  local a vals
  a=$(q "$NEW" "$2")
  vals=$(q "$REF" "$3" | tr '\n' ' ')
  check_eq "$1: $a within mean +- max($4 std, $5) of the seeds' $vals" \
    "$(echo "$vals" | awk -v a="$a" -v k="$4" -v f="$5" '{
        if (a == "" || NF < 2) { print 0; exit }
        for (i = 1; i <= NF; i++) { m += $i; m2 += $i * $i }
        m /= NF; sd = sqrt((m2 - NF * m * m) / (NF - 1)); if (sd < 0) sd = 0
        band = k * sd; if (band < f) band = f
        d = a - m; if (d < 0) d = -d; print (d <= band) }')" 1
}
within_columns() {
  local ref=$1 c
  shift
  for c in "$@"; do
    within "${c%%:*}" "SELECT ${c%%:*} FROM summaries WHERE job_id = 1" \
      "SELECT ${c%%:*} FROM summaries WHERE job_id = $ref" abs "${c#*:}"
  done
}
within_sigma_p() {
  local ref=$1 tol=$2 s sql
  shift 2
  for s in "$@"; do
    sql="SELECT sigma_p FROM sample_data WHERE job_id = %s ORDER BY abs(s - $s) LIMIT 1"
    # shellcheck disable=SC2059
    within "sigma_n^p at s = $s" "$(printf "$sql" 1)" "$(printf "$sql" "$ref")" rel "$tol"
  done
}
