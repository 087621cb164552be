# long_paper_windows.sh (ctest label "long", not in CI; about an hour of one
# core): the paper-windows base case at W = 5 (jobs/paper-windows-dt.ini,
# [sweep pw-dt] seed 1: D = 5, W = 5, phi0 = 0.5, I = 0.01, L_stop = 6 D)
# through the real queue, against the committed campaign database
# (docs/validation/paper-windows.db):
#   - against the committed run of the same job (the same fill):
#     sigma_n^p at s = 15, 25 and 35 within 10%, the L(s) slope within 0.05,
#     K_y and K_z within 0.05, theta within 1.5 degrees, nu_m within 0.005;
#   - against the default-dt arm's seeds (the same job on other fills):
#     K_y, K_z and the L(s) slope within mean +- max(3 std, 0.03).
# A change of the physics or of the analysis that moves any of them fails;
# a change at round-off (another summation order) does not.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_long_paper_windows
source "$(dirname "$0")/long_lib.sh"
REF="$SRC/docs/validation/paper-windows.db"
NEW=b.db
check "the committed campaign database exists" [ -f "$REF" ]
long_run "$NEW" --set D=5 --set W=5 --set phi0=0.5 --set I=0.01 --set L_stop=30 --set seed=1
ref=$(long_ref "$NEW" "$REF")
check "the committed run of the same job" [ -n "$ref" ]
within_sigma_p "$ref" 0.10 15 25 35
within_columns "$ref" Ls_slope:0.05 Ky:0.05 Kz:0.05 theta_deg:1.5 nu_m:0.005
arm="SELECT m.%s FROM summaries m JOIN jobs j ON j.id = m.job_id
     WHERE j.sweep = 'pw-dt' AND j.integrator = 'explicit' AND j.state = 'done'
       AND j.wall_spin = 'free' AND j.mu_r_wall = 1
       AND j.dt = (SELECT dt FROM jobs WHERE id = $ref) ORDER BY j.seed"
for c in Ky Kz Ls_slope; do
  # shellcheck disable=SC2059
  within_seeds "$c against the seeds" "SELECT $c FROM summaries WHERE job_id = 1" \
    "$(printf "$arm" "$c")" 3 0.03
done
finish
