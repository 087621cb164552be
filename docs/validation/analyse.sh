#!/bin/bash
# analyse.sh DB JOB_ID...: the numbers docs/validation.md quotes for each job,
# every one from SQL on the results database (sqlite3 with its math
# functions), so anyone can re-run them on docs/validation/validation.db.
#   summary      the summary row (schema 4; `grainpress summarize` recomputes it)
#   e-folding    sigma_n^p = A exp(L / l): least squares of ln sigma_p on the
#                plug length at the middle of each sample interval, over
#                L >= 2D; l in units of D
#   L(s)         least squares of L_direct on s over 2D <= L_direct <= 10D
#   K_z(x/L)     K_z and K_y profiles in the plug against x / L_direct,
#                averaged over the window samples, in tenths of L
set -u
db=$1
shift
for id in "$@"; do
  echo "== job $id: $(sqlite3 "$db" "SELECT 'D=' || D || ' W=' || W || ' phi0=' || phi0 ||
        ' I=' || I || ' dt=' || dt || ' s_max=' || s_max || ' sweep=' || sweep
        FROM jobs WHERE id = $id")"
  sqlite3 -header -column "$db" "
    SELECT round(nu_m, 4) nu_m, nu_m_fallback fb, round(phi0_measured, 3) phi0,
           round(theta_deg, 2) theta, round(theta_std, 2) th_sd, n_theta,
           round(Ky, 3) Ky, round(Ky_std, 3) Ky_sd, round(Kz, 3) Kz, round(Kz_std, 3) Kz_sd, n_K,
           round(Kz_fit, 3) Kz_fit, round(Kz_fit_err, 3) err, round(Kz_fit_meas, 3) Kz_fit_meas,
           round(Kz_fit_abs, 3) Kz_fit_abs, n_fit,
           round(sigmaT, 2) sT, round(sigmaT_std, 2) sT_sd, round(sigmaT_pred, 2) sT_pred,
           round(alpha, 3) alpha, round(Z, 2) Z, round(max_overlap, 4) overlap,
           round(Ls_slope, 3) Ls, round(Ls_slope_err, 3) Ls_err, round(Ls_resid, 2) Ls_res,
           n_Ls, round(Ls_fit_slope, 3) Ls_fit, round(Ls_predicted, 3) Ls_pred,
           round(L_direct_max / D, 2) \"Lmax/D\", n_samples,
           round(sigmaT_Lfit, 2) sT_Lfit, round(sigmaT_Lfit_std, 2) sT_Lfit_sd,
           round(Kz_fit_Lfit, 3) Kz_fit_Lfit, round(Kz_fit_Lfit_err, 3) Kz_fit_Lfit_err
    FROM summary WHERE job_id = $id"
  sqlite3 -header -column "$db" "
    WITH p AS (SELECT a.s, 0.5 * (a.L_direct + b.L_direct) AS L, a.sigma_p, j.D
               FROM sample_data a JOIN sample_data b ON b.job_id = a.job_id AND b.idx = a.idx - 1
               JOIN jobs j ON j.id = a.job_id
               WHERE a.job_id = $id AND a.sigma_p > 0),
         w AS (SELECT L AS x, ln(sigma_p) AS y, D FROM p WHERE L >= 2 * D),
         f AS (SELECT count(*) n, avg(x) mx, avg(y) my, avg(x * x) mxx, avg(x * y) mxy, max(D) D FROM w)
    SELECT n AS n_efold, round((mxy - mx * my) / (mxx - mx * mx), 5) AS dlnsigma_dL,
           round(1.0 / ((mxy - mx * my) / (mxx - mx * mx)) / D, 3) AS efold_over_D FROM f"
  sqlite3 -header -column "$db" "
    WITH w AS (SELECT s.step, s.L_direct L FROM sample_data s JOIN jobs j ON j.id = s.job_id
               WHERE s.job_id = $id AND s.L_direct BETWEEN 2 * j.D AND 10 * j.D)
    SELECT round(p.x / w.L, 1) AS x_over_L, round(avg(p.Kz), 3) AS Kz, round(avg(p.Ky), 3) AS Ky,
           round(avg(p.alpha), 3) alpha, count(*) n
    FROM profile_data p JOIN w ON w.step = p.step
    WHERE p.job_id = $id AND p.x <= 1.2 * w.L GROUP BY 1 ORDER BY 1"
done
