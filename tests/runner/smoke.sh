# smoke.sh: jobs/smoke.ini from enqueue to summaries through the real
# engine, HDF5 checkpoints and SQLite, by `grainpress demo` (enqueue, two
# worker processes, the summary table), and the summary rows checked for
# sane values: what the physics of a short compaction must give, with
# ranges wide enough for two seeds of a tiny cell and narrow enough that a
# broken observable (a sign, a unit, a missing sample) fails.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_smoke
"$G" demo --db s.db --jobs 2 --checkpoint-every 2 "$SRC/jobs/smoke.ini" >demo.out 2>demo.log
check_eq "demo exit status" "$?" 0
check_match "demo printed the query it ran" demo.out '^\$ grainpress query --db s.db "SELECT job_id, D'
check_match "demo printed the summary table" demo.out '^\(2 rows\)$'
check_eq "both jobs done" "$(q s.db "SELECT group_concat(state) FROM jobs")" "done,done"
check_eq "two workers ran them" \
  "$(q s.db "SELECT count(DISTINCT worker) FROM events WHERE event = 'finished'")" 2
check "checkpoints (HDF5) were written" test -s s.runs/job-1/checkpoint.h5 -a -s s.runs/job-2/checkpoint.h5
if command -v h5dump >/dev/null; then
  check "h5dump reads a checkpoint" h5dump -H s.runs/job-1/checkpoint.h5 >/dev/null
fi

# in RANGE: every summary row has lo < col < hi (and a value).
in_range() { # COLUMN LO HI
  [ "$(q s.db "SELECT count(*) FROM summary WHERE $1 > $2 AND $1 < $3")" = 2 ]
}
for c in "n_samples 19 23" "nu_m 0.35 0.65" "phi0_measured 0.3 0.9" "theta_deg 1 30" \
  "n_theta 0 100" "Ky 0.2 1.5" "Kz 0.2 1.5" "n_K 0 100" "Kz_fit 0.1 2" "Kz_fit_err 0 0.5" \
  "n_fit 2 100" "sigmaT 0.1 50" "sigmaT_pred 0.1 50" "alpha 0.5 1.000001" "Z 2 8" \
  "max_overlap 0 0.02" "Ls_predicted 0.5 5"; do
  set -- $c
  check "summary: $1 in ($2, $3) [$(q s.db "SELECT group_concat(printf('%.4g', $1), ', ') FROM summary")]" \
    in_range "$@"
done
check_eq "samples: complete, indices 0..n-1" \
  "$(for id in 1 2; do samples_complete s.db $id && echo y; done | tr -d '\n')" yy
check_eq "samples: sigma_p >= 0 and growing (last 3 above first 3)" \
  "$(q s.db "SELECT count(*) FROM jobs j WHERE
       (SELECT min(sigma_p) FROM sample_data WHERE job_id = j.id) >= 0 AND
       (SELECT avg(sigma_p) FROM (SELECT sigma_p FROM sample_data WHERE job_id = j.id
                                  ORDER BY step DESC LIMIT 3)) >
       (SELECT avg(sigma_p) FROM (SELECT sigma_p FROM sample_data WHERE job_id = j.id
                                  ORDER BY step LIMIT 3))")" 2
check_eq "samples: the plug grows (L at the end > 2 D)" \
  "$(q s.db "SELECT count(*) FROM jobs j WHERE (SELECT max(L_direct) FROM sample_data
              WHERE job_id = j.id) > 2 * j.D")" 2
check_eq "profiles: every sample has bins, phi near 1 in the plug" \
  "$(q s.db "SELECT count(DISTINCT job_id) FROM profiles WHERE phi > 0.8 AND phi < 1.25 AND x < 2")" 2
check_eq "the summary table lists what the view holds" \
  "$(grep -cE '^ +[12] +2 +4 ' demo.out)" 2
finish
