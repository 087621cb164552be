# report.sh: `grainpress report` end to end, on tiny real jobs:
# a sweep "tiny" of D = 2, 3 with snapshots (jobs 1, 2), a one-job sweep
# "one" without snapshots (job 3), a queued job never run (job 4).
#   1. The job report of job 2: every figure (fig1, fig3a..fig3i) is a PNG
#      of the size index.html declares (and the size the code sets: 720 x
#      540 for the panels) and a well-formed SVG; its script and data exist;
#      index.html refers only to files that exist; a script redraws its
#      figure with plain gnuplot.  The database is not changed (read-only).
#   2. The numbers in the data files are the database's: fig3d (s,
#      sigma_p) against the samples view, fig3e (x, sxx, syy, szz) against
#      the first sample's profile, fig5 against the summary view.
#   3. The sweep report: Figure 5 (D varies) and Figure 4 (snapshots);
#      --with-jobs adds the job reports, linked; a sweep varying I gives
#      Figure 7 (log axis, prediction band), one varying phi0 Figure 6.
#   4. Missing data: a job without snapshots has no fig1 and says why, the
#      other figures are drawn; a one-job sweep has no Figure 5 and says
#      why; gnuplot not installed: exit 1, the message names gnuplot-nox,
#      scripts and data are there, no picture is claimed.
#   5. A running job (a copy of the database with job 2 put back to
#      running, its profiles and summary gone, half its samples): B and D
#      are drawn from what exists, titles say "running", the profile panels
#      say why not, and the figures of an earlier report in the same folder
#      that this one cannot draw are removed, not left to mislead.
#   6. Refusals: unknown job, unknown sweep, a job with no samples, a sweep
#      with no done job (exit 2), a missing database (exit 3), bad usage
#      (exit 2): each with its message, and no report folder is made.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_report
source "$(dirname "$0")/report_lib.sh"
PANELS="fig3a fig3b fig3c fig3d fig3e fig3f fig3g fig3h fig3i"

report_jobs r.db
"$G" enqueue --db r.db --set D=3 "${TINY[@]}" --set seed=2 --set sweep=one >/dev/null 2>&1
"$G" work --db r.db --jobs 2 --until-empty 2>work.log
check_eq "jobs 1-3 done" "$(q r.db "SELECT group_concat(state) FROM jobs")" "done,done,done"
"$G" enqueue --db r.db --set D=2 "${TINY[@]}" --set seed=3 --set sweep=later >/dev/null 2>&1
sum_db() { cat r.db r.db-wal 2>/dev/null | md5sum; }
before=$(sum_db)

# 1. the job report
"$G" report --db r.db --job 2 --out job2 >out.txt 2>err.txt
check_eq "report --job 2: exit 0" "$?" 0
check_eq "prints the index path" "$(cat out.txt)" "job2/index.html"
for f in fig1 $PANELS; do
  wh=$(img_size job2 $f)
  check "$f: index.html shows it with its size" test -n "$wh"
  check "$f.png is a PNG of $wh pixels" png_ok job2/$f.png ${wh:-0 0}
  check "$f.svg is a well-formed SVG" svg_ok job2/$f.svg
  check "$f.gp and $f.dat written" test -s job2/$f.gp -a -s job2/$f.dat
done
for f in $PANELS; do
  check_eq "$f: 720 x 540 as the code sets" "$(img_size job2 $f)" "720 540"
done
check "index.html refers only to files that exist" refs_exist job2
check_match "index.html has the job's parameters" job2/index.html '<th>snapshot_s</th><td>1, 3, 5, 7, 9, 11</td>'
check_match "index.html has the summary table" job2/index.html '<th>Kz_fit</th>'
check_match "Figure 3D is on a log axis" job2/fig3d.gp 'set logscale y'
check_match "Figure 3D draws the fitted model" job2/fig3d.gp 'model, K_z = '
check_eq "the database is unchanged (opened read-only)" "$(sum_db)" "$before"
rm job2/fig3b.png job2/fig3b.svg
check "fig3b.gp redraws fig3b with plain gnuplot" sh -c 'cd job2 && gnuplot fig3b.gp 2>/dev/null'
check "... fig3b.png again" png_ok job2/fig3b.png 720 540

# 2. the data files hold the database's numbers
Q=(-batch -cmd ".timeout 10000" -cmd ".nullvalue NaN" -separator " " r.db)
block job2/fig3d.dat 0 | awk '{ print $1, $2 }' >d_file.txt
sqlite3 "${Q[@]}" "SELECT s, sigma_p FROM samples WHERE job_id = 2 AND sigma_p > 0 ORDER BY step" >d_db.txt
check "fig3d.dat: s, sigma_p are the samples view's" same_numbers d_file.txt d_db.txt
block job2/fig3e.dat 0 >e_file.txt
sqlite3 "${Q[@]}" "SELECT x, sxx, syy, szz FROM profiles WHERE job_id = 2 AND step =
  (SELECT step FROM samples WHERE job_id = 2 AND idx = 0) ORDER BY k" >e_db.txt
check "fig3e.dat: the first sample's x, sxx, syy, szz are the profiles view's" \
  same_numbers e_file.txt e_db.txt
block job2/fig3a.dat 0 >a_file.txt
sqlite3 "${Q[@]}" "SELECT x, phi FROM profiles WHERE job_id = 2 AND step =
  (SELECT step FROM samples WHERE job_id = 2 AND idx = 0) ORDER BY k" >a_db.txt
check "fig3a.dat: phi = nu / nu_m is the profiles view's" same_numbers a_file.txt a_db.txt
check_match "fig3d.dat: the model's K_z is the summary's" job2/fig3d.dat \
  "K_z = $(q r.db "SELECT printf('%.10s', Kz_fit) FROM summary WHERE job_id = 2")"

# 3. the sweep report
"$G" report --db r.db --sweep tiny --out sw >out.txt 2>err.txt
check_eq "report --sweep tiny: exit 0" "$?" 0
for f in fig5 fig4; do
  wh=$(img_size sw $f)
  check "$f.png is a PNG of the size index.html gives ($wh)" png_ok sw/$f.png ${wh:-0 0}
  check "$f.svg is a well-formed SVG" svg_ok sw/$f.svg
done
check_eq "fig5: 1100 x 880" "$(img_size sw fig5)" "1100 880"
check "D varies: no Figure 6 or 7" test ! -e sw/fig6.png -a ! -e sw/fig7.png
check "index.html refers only to files that exist" refs_exist sw
grep -v '^#' sw/fig5.dat | awk '{ $NF = ""; $(NF - 1) = ""; print }' | sed 's/ *$//' >s_file.txt
sqlite3 "${Q[@]}" "SELECT D, job_id, nu_m, theta_deg, theta_std, Kz_fit, Kz_fit_err, Kz, Kz_std,
  Ky, Ky_std, sigmaT, sigmaT_std, sigmaT_pred, Ls_slope, Ls_slope_err, Ls_predicted,
  Kz_fit_meas, Kz_fit_meas_err
  FROM summary WHERE sweep = 'tiny' ORDER BY D" >s_db.txt
check "fig5.dat: the rows of the summary view" same_numbers s_file.txt s_db.txt
check_match "fig4 shows both gaps" sw/fig4.dat 'panel 1: job 2, D = 3'
"$G" report --db r.db --sweep tiny --with-jobs --out swj >/dev/null 2>&1
check_eq "--with-jobs: exit 0" "$?" 0
check "--with-jobs: job reports written" test -s swj/job-1/index.html -a -s swj/job-2/index.html
check_match "... and linked" swj/index.html 'href="job-2/index.html"'
check "... all links resolve" refs_exist swj

# 3b. sweeps varying phi0 or I (copies of the database with job 1's
#     parameters changed, so no new simulation): Figure 6 and Figure 7
q r.db ".backup i.db"
q i.db "UPDATE jobs SET D = 3, I = 0.1 WHERE id = 1"
"$G" report --db i.db --sweep tiny --out swi >/dev/null 2>&1
check_eq "a sweep varying I: exit 0" "$?" 0
check "... Figure 7, 1500 x 880" png_ok swi/fig7.png 1500 880
check "... as a valid SVG" svg_ok swi/fig7.svg
check "... and no Figure 5 or 6" test ! -e swi/fig5.png -a ! -e swi/fig6.png
check_match "... I on a log axis" swi/fig7.gp 'set logscale x'
check_match "... the L(s) slope against the prediction band" swi/fig7.gp 'filledcurves'
q r.db ".backup p.db"
q p.db "UPDATE jobs SET D = 3, phi0 = 0.4 WHERE id = 1"
"$G" report --db p.db --sweep tiny --out swp >/dev/null 2>&1
check_eq "a sweep varying phi0: exit 0" "$?" 0
check "... Figure 6, 1100 x 880" png_ok swp/fig6.png 1100 880
check "... and no Figure 5 or 7" test ! -e swp/fig5.png -a ! -e swp/fig7.png

# 4. missing data
"$G" report --db r.db --job 3 --out job3 >/dev/null 2>err.txt
check_eq "job without snapshots: exit 0" "$?" 0
check_match "... says Figure 1 is missing and why" err.txt 'fig1 .* not drawn: job 3 has no snapshots'
check "... no fig1 picture" test ! -e job3/fig1.png
check "... the panels are drawn" png_ok job3/fig3d.png 720 540
check_match "... index.html lists it as not drawn" job3/index.html '<li>fig1: .*no snapshots'
check "... index.html refers only to files that exist" refs_exist job3
"$G" report --db r.db --sweep one --out one >/dev/null 2>err.txt
check_eq "one-job sweep: exit 0" "$?" 0
check_match "... says why there is no Figure 5-7" err.txt 'do not vary D, phi0 or I.*need two values'
check_match "... and why no Figure 4" err.txt 'no job of sweep one has snapshots'
check "... index.html written, no figure claimed" sh -c '! grep -q "<img" one/index.html'
GRAINPRESS_GNUPLOT=/nonexistent/gnuplot "$G" report --db r.db --job 2 --out nognu >/dev/null 2>err.txt
check_eq "gnuplot missing: exit 1" "$?" 1
check_match "... the message says what to install" err.txt 'gnuplot-nox'
check "... scripts and data written" test -s nognu/fig3d.gp -a -s nognu/fig3d.dat
check "... no picture, none claimed" sh -c '! ls nognu/*.png 2>/dev/null | grep -q . && ! grep -q "<img" nognu/index.html'

# 5. a running job (simulated on a copy)
q r.db ".backup run.db"
q run.db "UPDATE jobs SET state = 'running' WHERE id = 2; DELETE FROM profile_data WHERE job_id = 2;
          DELETE FROM summaries WHERE job_id = 2; DELETE FROM sample_data WHERE job_id = 2 AND idx > 15"
cp -r job2 running
"$G" report --db run.db --job 2 --out running >/dev/null 2>err.txt
check_eq "running job: exit 0" "$?" 0
check "... B and D drawn" png_ok running/fig3d.png 720 540
check "... B drawn" png_ok running/fig3b.png 720 540
check_match "... its titles say it is running" running/fig3d.gp 'running: s = 7.5 of 12 so far'
check_match "... and index.html's title" running/index.html '<h1>.*running'
check_match "... the profile panels say why not" err.txt 'fig3a .* not drawn: the job is not done'
check "... the earlier report's fig3a is removed" test ! -e running/fig3a.png -a ! -e running/fig3a.dat
check "... index.html refers only to files that exist" refs_exist running
check_eq "... fig3d.dat has the 16 samples so far" "$(block running/fig3d.dat 0 | wc -l)" \
  "$(q run.db "SELECT count(*) FROM samples WHERE job_id = 2 AND sigma_p > 0")"

# 6. refusals: message, exit code, no folder
refused() { # NAME CODE REGEX ARGS...
  local name=$1 code=$2 re=$3
  shift 3
  "$G" report "$@" >/dev/null 2>err.txt
  check_eq "$name: exit $code" "$?" "$code"
  check_match "$name: message" err.txt "$re"
  check "$name: no report folder" test ! -e nothing
}
refused "unknown job" 2 'job 99: no such job in r.db; nothing written' --db r.db --job 99 --out nothing
refused "unknown sweep" 2 "sweep 'nope': no such sweep" --db r.db --sweep nope --out nothing
refused "job without samples" 2 'job 4 is queued and has no samples yet' --db r.db --job 4 --out nothing
refused "sweep with no done job" 2 "sweep 'later': none of its 1 job.* is done" --db r.db --sweep later --out nothing
refused "missing database" 3 'database none.db: No such file' --db none.db --job 1 --out nothing
refused "no --out" 2 'give --out DIR' --db r.db --job 1
refused "both --job and --sweep" 2 'one of them' --db r.db --job 1 --sweep tiny --out nothing
refused "bad job id" 2 '--job x: must be a job id' --db r.db --job x --out nothing
check "no database was created" test ! -e none.db
"$G" report --help >help.txt
check_eq "--help: exit 0" "$?" 0
check_match "--help explains --job and --sweep" help.txt '--sweep NAME .*Figure 5, 6 or 7'
finish
