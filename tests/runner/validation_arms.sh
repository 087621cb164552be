# validation_arms.sh: docs/validation/arms.sql keeps every arm of the
# paper-windows campaign's same-fill tests apart and measures each against
# the model's own arm.  On a copy of the committed campaign database where
# only the default-dt fills are done, the wall-spin probe (sweep pw-dt, so
# its dt and integrator are the reference's) and the mu_r_wall = 2e-3 probe
# are given the reference fills' summaries with K_y + 0.2 and K_z - 0.1:
# each must come out as its own arm, 0.2 (0.1) from a reference that still
# holds exactly the three default fills.  arms_implicit.sql measures the
# same arms against the implicit_damping one.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_validation_arms
SQL="$SRC/docs/validation/arms.sql"
cp "$SRC/docs/validation/paper-windows.db" pw.db
chmod u+w pw.db
REF="sweep = 'pw-dt' AND integrator = 'explicit' AND wall_spin = 'free' AND mu_r_wall = 1
     AND dt = (SELECT max(dt) FROM jobs WHERE sweep = 'pw-dt' AND integrator = 'explicit')"
q pw.db "UPDATE jobs SET state = 'queued' WHERE NOT ($REF);
         DELETE FROM summaries WHERE job_id IN (SELECT id FROM jobs WHERE state != 'done');"
check_eq "the copy holds the three default fills done" \
  "$(q pw.db "SELECT count(*) FROM jobs WHERE state = 'done' AND $REF")" 3
ref_ky=$(q pw.db "SELECT printf('%.4g', avg(Ky)) FROM summaries")
# probe ARM_WHERE KY_SHIFT KZ_SHIFT: the probe's jobs done, each with the
# summary of the reference fill of its seed, shifted
probe() {
  q pw.db "INSERT INTO summaries (job_id, Ky, Kz, theta_deg, nu_m, Ls_slope, max_overlap)
           SELECT p.id, s.Ky + $2, s.Kz + $3, s.theta_deg, s.nu_m, s.Ls_slope, s.max_overlap
           FROM jobs p JOIN jobs r ON r.seed = p.seed AND r.id IN (SELECT id FROM jobs WHERE $REF)
           JOIN summaries s ON s.job_id = r.id
           WHERE p.id IN (SELECT id FROM jobs WHERE $1);
           UPDATE jobs SET state = 'done' WHERE $1;"
}
probe "wall_spin = 'locked'" 0.2 0
probe "sweep = 'pw-murwall' AND mu_r_wall = 0.002" 0 -0.1
sqlite3 -separator '|' pw.db <"$SQL" >arms.out 2>arms.err
check_eq "arms.sql runs" "$?" 0
row() { awk -F'|' -v q="$1" -v a="$2" '$1 == q && $2 == a' arms.out; } # QUANTITY ARM
col() { row "$1" "$2" | cut -d'|' -f"$3"; }                             # ... FIELD
check_eq "K_y has three arms: the reference and the two probes" \
  "$(awk -F'|' '$1 == "Ky"' arms.out | wc -l)" 3
check_eq "the reference arm holds the three default fills" \
  "$(col Ky 'explicit dt 9.938e-05' 3)" 3
check_eq "and their mean alone" "$(col Ky 'explicit dt 9.938e-05' 4)" "$ref_ky"
check_eq "the wall-spin probe is its own arm, K_y up by 0.2 on every fill" \
  "$(col Ky 'explicit dt 9.938e-05 wall_spin locked' 8)" 'every seed by +0.2'
check_eq "its K_z unchanged" "$(col Kz 'explicit dt 9.938e-05 wall_spin locked' 8)" 'equal'
check_eq "the mu_r_wall probe is its own arm, K_z down by 0.1 on every fill" \
  "$(col Kz 'explicit dt 9.938e-05 mu_r_wall 0.002' 8)" 'every seed by -0.1'
check_eq "the mu_r_wall = 10 probe, not done, is no arm" \
  "$(grep -c 'mu_r_wall 10' arms.out)" 0
(cd "$SRC" && sqlite3 -readonly -separator '|' docs/validation/paper-windows.db \
  <docs/validation/arms_implicit.sql) >impl.out 2>impl.err
check_eq "arms_implicit.sql runs on the committed database" "$?" 0
check_eq "and takes the implicit_damping arm as the reference of every quantity" \
  "$(awk -F'|' '$7 == "(reference)" { print $2 }' impl.out | sort -u)" \
  "implicit_damping dt 0.0003969"
finish
