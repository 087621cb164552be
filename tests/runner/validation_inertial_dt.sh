# validation_inertial_dt.sh: docs/validation/inertial_dt.sql sets the
# explicit dt/2 job of the I sweep against the implicit_damping job of the
# same fill and against the second fill.  On a copy of the committed campaign
# database, its I sweep made not run (queued, no results), the I = 1 jobs (implicit seeds 1 and 2, explicit seed 1) are
# given job 66's summary and samples, shifted: K_y +0.02 explicit and +0.05
# on the second fill (within the fills), K_z +0.1 explicit and +0.01 on the
# second fill (beyond), sigma_p x 1.01 explicit and x 1.2 on the second fill.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_validation_inertial_dt
SQL="$SRC/docs/validation/inertial_dt.sql"
cp "$SRC/docs/validation/paper-windows.db" pw.db
chmod u+w pw.db
sqlite3 -separator '|' pw.db <"$SQL" >committed.out 2>committed.err
check_eq "runs on the committed database" "$?" 0
q pw.db "CREATE TEMP TABLE isweep AS SELECT id FROM jobs WHERE sweep = 'pw-inertial';
         DELETE FROM profile_data WHERE job_id IN isweep;
         DELETE FROM sample_data WHERE job_id IN isweep;
         DELETE FROM summaries WHERE job_id IN isweep;
         UPDATE jobs SET state = 'queued' WHERE id IN isweep AND state = 'done'"
base=$(q pw.db "SELECT id FROM jobs WHERE sweep = 'pw-base' AND seed = 1 AND state = 'done'")
check "the base case's seed 1 is done in the committed database" [ -n "$base" ]
at() { # INTEGRATOR SEED: the I = 1 job of the I sweep
  q pw.db "SELECT id FROM jobs WHERE sweep = 'pw-inertial' AND I = 1 AND integrator = '$1'
           AND seed = $2 AND state != 'cancelled'"
}
im1=$(at implicit_damping 1)
im2=$(at implicit_damping 2)
ex1=$(at explicit 1)
check "the I sweep has its I = 1 jobs" [ -n "$im1" ] && [ -n "$im2" ] && [ -n "$ex1" ]
give() { # JOB KY_SHIFT KZ_SHIFT SIGMA_FACTOR: job 66's results, shifted, and done
  q pw.db "INSERT INTO summaries (job_id, Ky, Kz, Kz_fit, theta_deg, nu_m, Ls_slope, max_overlap)
           SELECT $1, Ky + $2, Kz + $3, Kz_fit, theta_deg, nu_m, Ls_slope, max_overlap
           FROM summaries WHERE job_id = $base;
           INSERT INTO sample_data (job_id, step, idx, s, sigma_p)
           SELECT $1, step, idx, s, sigma_p * $4 FROM sample_data WHERE job_id = $base;
           UPDATE jobs SET state = 'done' WHERE id = $1;"
}
run() { sqlite3 -separator '|' pw.db <"$SQL" >"$1" 2>"$1.err"; }
col() { awk -F'|' -v q="$2" '$2 == q' "$1" | cut -d'|' -f"$3"; } # FILE QUANTITY FIELD

run none.out
check_eq "runs on it with the I sweep not run" "$?" 0
check_eq "and has no row while no explicit job is done" "$(wc -l <none.out)" 0

give "$im1" 0 0 1
give "$ex1" 0.02 0.1 1.01
run one.out
check_eq "with one fill: a row per quantity at I = 1" \
  "$(cut -d'|' -f1 one.out | sort -u)" 1
check_eq "K_y explicit - implicit" "$(col one.out Ky 5)" "+0.02"
check_eq "no fills' spread yet" "$(col one.out Ky 6)" ""
check_eq "so no verdict" "$(col one.out Ky 7)" ""

give "$im2" 0.05 0.01 1.2
run two.out
check_eq "K_y: the fills' spread" "$(col two.out Ky 6)" "+0.05"
check_eq "K_y +0.02 within it" "$(col two.out Ky 7)" "within the fills"
check_eq "K_z +0.1 beyond +0.01" "$(col two.out Kz 7)" "beyond"
check_eq "sigma_p at s = 25 within its fills" "$(col two.out 'sigma_p(s=25)' 7)" "within the fills"
check_eq "the implicit value is job 66's" "$(col two.out Ky 3)" \
  "$(q pw.db "SELECT printf('%.4g', Ky) FROM summaries WHERE job_id = $base")"
check_eq "every quantity and the three stresses" "$(wc -l <two.out)" 10
finish
