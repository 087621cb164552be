# enqueue_cli.sh: `grainpress enqueue` and the small commands, end to end.
# Sweeps expand (count, order, values, label); ids are printed; enqueuing
# again adds nothing and says so; every kind of bad input is refused with
# its message and exit status 2, and the database stays byte-identical (or
# is not created at all).  Also: query (read-only, --csv), show, status,
# cancel, retry, exit codes, --help on every command.  No job is run.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_enqueue_cli

cat >sweep.ini <<'EOF'
; 3 gaps x 2 seeds, and one single job
[sweep gaps]
D = 2, 3, 4
phi0 = 0.3
seed = 1, 2
s_max = 4
[job lone]
D = 3
phi0 = 0.25
I = 0.1
s_max = 4
EOF
"$G" enqueue --db e.db sweep.ini >out.txt 2>err.txt
check_eq "enqueue exit status" "$?" 0
check_eq "ids printed, one per line" "$(tr '\n' ' ' <out.txt)" "1 2 3 4 5 6 7 "
check_match "count reported" err.txt "enqueued 7 new job\(s\), 0 already present"
check_eq "sweep order (last key fastest), values and labels" \
  "$(q e.db "SELECT group_concat(D || '/' || seed || '/' || phi0 || '/' || sweep, ' ')
              FROM (SELECT * FROM jobs ORDER BY id)")" \
  "2.0/1/0.3/gaps 2.0/2/0.3/gaps 3.0/1/0.3/gaps 3.0/2/0.3/gaps 4.0/1/0.3/gaps 4.0/2/0.3/gaps 3.0/1/0.25/lone"
check_eq "W resolved to 100 / D, all queued" \
  "$(q e.db "SELECT count(*) FROM jobs WHERE abs(W * D - 100) < 1e-9 AND state = 'queued'")" 7

"$G" enqueue --db e.db sweep.ini >out.txt 2>err.txt
check_eq "again: exit status 0" "$?" 0
check_eq "again: no ids printed" "$(cat out.txt)" ""
check_match "again: says so" err.txt "job 1 already present \(queued\).* not added"
check_match "again: count reported" err.txt "enqueued 0 new job\(s\), 7 already present"
check_eq "again: still 7 jobs" "$(q e.db "SELECT count(*) FROM jobs")" 7
# --set: explicit defaults and another label are the same job; a list sweeps.
"$G" enqueue --db e.db --set D=2 --set phi0=0.3 --set seed=1,3 --set s_max=4 --set I=0.01 \
  --set sweep=other >out.txt 2>err.txt
check_eq "--set: only the new combination added" "$(tr '\n' ' ' <out.txt)" "8 "
check_match "--set: the old one named" err.txt "job 1 already present"

# Bad input: refused, exit 2, message, database untouched.
cp e.db e.before
bad() { # NAME EXPECTED-MESSAGE-REGEX ARGS...
  local name=$1 re=$2
  shift 2
  "$G" enqueue --db e.db "$@" >"bad_$name.out" 2>"bad_$name.err"
  local rc=$?
  check_eq "$name: exit status 2" "$rc" 2
  check_match "$name: message" "bad_$name.err" "$re"
  check "$name: nothing printed on stdout" test ! -s "bad_$name.out"
  check "$name: database byte-identical" cmp -s e.db e.before
}
printf '[job]\nD = 3\nphi0 = 0.3\nfoo = 1\n' >unknown.ini
bad unknown "unknown.ini line 4: unknown parameter 'foo'" unknown.ini
printf '[job]\nD = 3x\n' >badnum.ini
bad badnum "badnum.ini line 2: .*D" badnum.ini
printf '[sweep]\nphi0 = 0.3\nD = 3, -1\n' >range.ini
bad range "range.ini line 3: .*-1.*" range.ini
printf '[job]\nD = 3\nphi0 = 0.8\n' >phi0.ini
bad phi0 "phi0.ini line 3: .*phi0.*0.7" phi0.ini
: >empty.ini
bad empty "empty.ini: no jobs" empty.ini
bad missing "nosuch.ini: cannot open" nosuch.ini
printf '[job]\nD = 3\nphi0 = 0.3\nD = 4\n' >dup.ini
bad dup "dup.ini line 4: duplicate key D .*first set at line 2" dup.ini
printf '[job]\nD = 3\nthis line has no equals sign\n' >syntax.ini
bad syntax "syntax.ini line 3: syntax error" syntax.ini
printf '[sweep s]\nW = 3\nD = 1.2, 3\nphi0 = 0.69\n' >reach.ini
bad unreachable "reach.ini line 4: \[sweep s\] job D=1.2: phi0 = 0.69: .*reaches at most" reach.ini
printf '[job]\nD = 3\nphi0 = 0.3\ndt = 0.01\n' >dt.ini
bad dt "dt.ini line 4: .*dt.*bound" dt.ini
# one bad file among good ones: none of them is enqueued
printf '[job]\nD = 5\nphi0 = 0.3\n' >good.ini
bad onebad "unknown.ini line 4" good.ini unknown.ini
bad set "--set #2 phi0=2|phi0.*2" --set D=3 --set phi0=2
bad setsyntax "expected NAME=VALUE" --set D3
bad setunknown "unknown parameter 'Dee'" --set Dee=3
bad option "unknown option --frobnicate" --frobnicate sweep.ini
bad nothing "give job files or --set" 
rm -f none.db
"$G" enqueue --db none.db unknown.ini >/dev/null 2>&1
check "bad input does not create a database" test ! -e none.db

# query: read-only, CSV with a header, aligned table.
"$G" query --db e.db --csv "SELECT id, D, sweep FROM jobs WHERE id <= 2 ORDER BY id" >csv.txt
check_eq "query --csv" "$(tr '\n' ' ' <csv.txt)" "id,D,sweep 1,2,gaps 2,2,gaps "
"$G" query --db e.db "SELECT id, sweep FROM jobs WHERE id = 7" >table.txt
check_match "query table: header" table.txt "^id  sweep$"
check_match "query table: row count" table.txt "^\(1 row\)$"
"$G" query --db e.db "DELETE FROM jobs" >/dev/null 2>q.err
check_eq "query refuses to write (exit 2)" "$?" 2
check_match "query: says why" q.err "read-only"
"$G" query --db e.db "SELECT 1; DELETE FROM jobs" >/dev/null 2>q.err
check_eq "query: one statement only (exit 2)" "$?" 2
"$G" query --db e.db "SELEC nonsense" >/dev/null 2>q.err
check_eq "query: bad SQL (exit 2)" "$?" 2
check "query left the database byte-identical" cmp -s e.db e.before
"$G" query --db e.db --csv "SELECT * FROM summary" >s.csv
check_eq "summary view columns" "$(head -1 s.csv | cut -d, -f1-25)" \
  "job_id,sweep,D,W,phi0,I,seed,dt,nu_m,phi0_measured,theta_deg,theta_std,Ls_slope,Ls_slope_err,Ls_predicted,Kz_fit,Kz_fit_err,Kz,Kz_std,Ky,Ky_std,sigmaT,sigmaT_std,sigmaT_pred,alpha"
"$G" query --db e.db --csv "SELECT * FROM samples LIMIT 0" >s.csv
check_eq "samples view columns" "$(head -1 s.csv | cut -d, -f1-9)" \
  "job_id,step,t,s,L,theta_deg,sigma_p,max_overlap,n_contacts"
"$G" query --db e.db --csv "SELECT * FROM profiles LIMIT 0" >s.csv
check_eq "profiles view columns" "$(head -1 s.csv | cut -d, -f1-14)" \
  "job_id,step,x,nu,phi,sxx,syy,szz,sxz,Z,Ky,Kz,mu,alpha"
"$G" query --db nosuch.db "SELECT 1" >/dev/null 2>&1
check_eq "query on a missing database: exit 3" "$?" 3
check "query does not create a database" test ! -e nosuch.db

# show, status, cancel, retry.
"$G" show --db e.db 7 >show.txt
check_eq "show exit status" "$?" 0
check_match "show: state" show.txt "^  state +queued$"
check_match "show: parameters" show.txt "^  phi0 +0.25$"
check_match "show: run directory" show.txt "^  run_dir +/.*/e.runs/job-7$"
"$G" show --db e.db 99 >/dev/null 2>&1
check_eq "show of a missing job: exit 2" "$?" 2
"$G" status --db e.db >st.txt
check_match "status counts" st.txt "jobs 8: queued 8  running 0  done 0  failed 0  cancelled 0"
"$G" cancel --db e.db 8 >/dev/null
check_eq "cancel" "$(q e.db "SELECT state FROM jobs WHERE id = 8")" cancelled
"$G" cancel --db e.db 8 >/dev/null 2>c.err
check_eq "cancel twice: exit 2" "$?" 2
check_match "cancel twice: says why" c.err "job 8 is cancelled"
"$G" retry --db e.db 7 >/dev/null 2>c.err
check_eq "retry of a queued job: exit 2" "$?" 2
"$G" retry --db e.db 8 >/dev/null
check_eq "retry of the cancelled job" "$(q e.db "SELECT state || ' ' || attempts FROM jobs WHERE id = 8")" "queued 0"

# Every command has --help (exit 0) and refuses unknown options (exit 2).
for c in enqueue work run status show cancel retry query demo; do
  "$G" $c --help >h.txt 2>&1
  check_eq "$c --help: exit 0" "$?" 0
  check_match "$c --help: usage" h.txt "^usage: grainpress $c"
  "$G" $c --db e.db --no-such-option >/dev/null 2>&1
  check_eq "$c --no-such-option: exit 2" "$?" 2
done
"$G" frobnicate >/dev/null 2>&1
check_eq "unknown command: exit 2" "$?" 2
"$G" work --db e.db --jobs 0 >/dev/null 2>&1
check_eq "work --jobs 0: exit 2" "$?" 2
finish
