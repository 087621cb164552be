# validation_overlap_nu.sh: docs/validation/overlap_nu.sql bounds the part
# of nu_m that overlap reads in, 0.75 Z delta_max^2, delta_max the larger of
# the summary's max_overlap and overlap_peak.  On a copy of the committed
# campaign database, a warn job of the I sweep, made queued without a
# summary, is given one with nu_m 0.6, Z 4, max_overlap 0.1 and
# overlap_peak 0.2: the bound is 0.75 x 4 x 0.04 = 0.12, nu_m less it
# 0.528; without Z (no plug of 2 D) no bound.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_validation_overlap_nu
SQL="$SRC/docs/validation/overlap_nu.sql"
cp "$SRC/docs/validation/paper-windows.db" pw.db
chmod u+w pw.db
sqlite3 -separator '|' pw.db <"$SQL" >committed.out 2>committed.err
check_eq "runs on the committed database" "$?" 0
id=$(q pw.db "SELECT min(id) FROM jobs WHERE sweep = 'pw-inertial' AND health = 'warn'
              AND integrator = 'implicit_damping'")
check "a warn job of the I sweep" [ -n "$id" ]
q pw.db "DELETE FROM summaries WHERE job_id = $id; UPDATE jobs SET state = 'queued' WHERE id = $id"
sqlite3 -separator '|' pw.db <"$SQL" >before.out 2>before.err
q pw.db "INSERT INTO summaries (job_id, nu_m, Z, max_overlap, overlap_peak)
         VALUES ($id, 0.6, 4, 0.1, 0.2); UPDATE jobs SET state = 'done' WHERE id = $id"
sqlite3 -separator '|' pw.db <"$SQL" >after.out 2>after.err
row=$(awk -F'|' -v j="$id" '$1 == j' after.out)
check_eq "one more row, the job's" "$(($(wc -l <after.out) - $(wc -l <before.out)))" 1
check_eq "delta_max is overlap_peak, the larger" "$(echo "$row" | cut -d'|' -f8)" 0.2000
check_eq "the bound 0.75 Z delta_max^2" "$(echo "$row" | cut -d'|' -f9)" 1.20e-01
check_eq "nu_m less it" "$(echo "$row" | cut -d'|' -f10)" 0.5280
q pw.db "UPDATE summaries SET overlap_peak = 0.05 WHERE job_id = $id"
sqlite3 -separator '|' pw.db <"$SQL" >abort.out 2>&1
check_eq "with overlap_peak the smaller, max_overlap" \
  "$(awk -F'|' -v j="$id" '$1 == j { print $8 }' abort.out)" 0.1000
q pw.db "UPDATE summaries SET Z = NULL WHERE job_id = $id"
sqlite3 -separator '|' pw.db <"$SQL" >noz.out 2>&1
check_eq "without Z: nu_m and delta_max, no Z, bound or nu_m less it" \
  "$(awk -F'|' -v j="$id" '$1 == j { print $6 "/" $7 "/" $8 "/" $9 "/" $10 }' noz.out)" "0.6000//0.1000//"
finish
