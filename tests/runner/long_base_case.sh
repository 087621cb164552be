# long_base_case.sh (ctest label "long", not in CI; ~1 h of one core):
# the reduced base case of the validation campaign (jobs/validation.ini,
# [job val-base]: D = 5, W = 5, phi0 = 0.5, I = 0.01, s_max = 30) through
# the real queue, and its headline numbers against bands around the
# committed validation run of the same job (docs/validation/validation.db,
# found by the job's parameter hash):
#   sigma_n^p at s = 15, 22.5 and 30 within 10%;
#   the L_direct(s) slope within 0.1; nu_m within 0.01;
#   K_y and K_z within 0.05.
# A change of the physics or of the analysis that moves any of them fails.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_long_base_case
source "$(dirname "$0")/long_lib.sh"
REF="$SRC/docs/validation/validation.db"
NEW=b.db
check "the committed validation database exists" [ -f "$REF" ]
long_run "$NEW" --set D=5 --set W=5 --set phi0=0.5 --set I=0.01 --set s_max=30
ref=$(long_ref "$NEW" "$REF")
check "the committed run of the same job" [ -n "$ref" ]
within_sigma_p "$ref" 0.10 15 22.5 30
within_columns "$ref" Ls_slope:0.1 nu_m:0.01 Ky:0.05 Kz:0.05
finish
