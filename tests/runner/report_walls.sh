# report_walls.sh: the walls' page of `grainpress report --sweep`, on tiny
# real jobs: a sweep "smooth" (D = 2: plates and piston at 0.1, smooth
# plates with a rough piston, a smooth piston with rough plates; D = 3 at
# 0.1) and a rough job of the same D = 2 cell in another sweep, the page's
# reference, beside a rough D = 2 job of another cell (I differs), which is
# not.
#   1. The sweep's page links walls/index.html; the walls' page draws
#      walls1 .. walls5 as PNGs of the declared sizes and well-formed SVGs,
#      with scripts and data, and refers only to files that exist.
#   2. Its data are the database's: the walls, mobilised friction, K_z and
#      sigma_T of each job as the summary view has them, the rough
#      reference included and the other cell left out; the paper's sigma_T
#      equals the prediction with mu_w where the plates are rough.
#   3. A sweep that sets no wall friction gets no walls' page and no link.
#   4. The database is not changed (opened read-only).
# An implicit_damping sweep of the same cell takes the implicit rough job
# as its reference and the explicit sweep does not (2).
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_report_walls
source "$(dirname "$0")/report_lib.sh"

T=(--set W=3 --set phi0=0.5 --set I=0.3 --set t_settle=1 --set s_max=12)
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set mu_t_wall=0.1 --set mu_t_piston=0.1 \
  --set sweep=smooth >/dev/null 2>&1
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set mu_t_wall=0.1 --set sweep=smooth >/dev/null 2>&1
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set mu_t_piston=0.1 --set sweep=smooth >/dev/null 2>&1
"$G" enqueue --db w.db --set D=3 "${T[@]}" --set mu_t_wall=0.1 --set mu_t_piston=0.1 \
  --set sweep=smooth >/dev/null 2>&1
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set sweep=rough >/dev/null 2>&1
"$G" enqueue --db w.db --set D=2 --set W=3 --set phi0=0.5 --set I=0.25 --set t_settle=1 \
  --set s_max=12 --set sweep=rough >/dev/null 2>&1
# the same cell integrated by implicit_damping: a smooth sweep and its rough
# reference (jobs 7 and 8), which are not the explicit sweep's, nor it theirs
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set mu_t_wall=0.1 --set mu_t_piston=0.1 \
  --set integrator=implicit_damping --set sweep=smooth-i >/dev/null 2>&1
"$G" enqueue --db w.db --set D=2 "${T[@]}" --set integrator=implicit_damping --set sweep=rough \
  >/dev/null 2>&1
"$G" work --db w.db --jobs 2 --until-empty 2>work.log
check_eq "jobs 1-8 done" "$(q w.db "SELECT group_concat(state) FROM jobs")" \
  "done,done,done,done,done,done,done,done"
sum_db() { cat w.db w.db-wal 2>/dev/null | md5sum; }
before=$(sum_db)

# 1. the page
"$G" report --db w.db --sweep smooth --out rep >out.txt 2>err.txt
check_eq "report --sweep smooth: exit 0" "$?" 0
check_match "stderr counts the walls' figures" err.txt "walls' page: 5 of 5 figure\\(s\\) drawn in rep/walls"
check_match "the sweep's page links the walls' page" rep/index.html '<a href="walls/index.html">'
check "the sweep's page refers only to files that exist" refs_exist rep
check "the walls' page refers only to files that exist" refs_exist rep/walls
for f in walls1 walls2 walls3 walls4 walls5; do
  wh=$(img_size rep/walls $f)
  check "$f: index.html shows it with its size" test -n "$wh"
  check "$f.png is a PNG of $wh pixels" png_ok rep/walls/$f.png ${wh:-0 0}
  check "$f.svg is a well-formed SVG" svg_ok rep/walls/$f.svg
  check "$f.gp and $f.dat written" test -s rep/walls/$f.gp -a -s rep/walls/$f.dat
done
check_match "walls1 draws the model's e-fold length" rep/walls/walls1.gp 'model D / \(2 μ_w K_z\)'
check_match "walls5 draws full mobilisation" rep/walls/walls5.gp 'μ_\{mob\} = μ_w'
check_match "the page lists the jobs drawn" rep/walls/index.html '<th>mu_mob_plates</th>'

# 2. the numbers are the database's (columns: job_id class mu_t_wall mu_t_piston D ...)
Q=(-batch -cmd ".timeout 10000" -cmd ".nullvalue NaN" -separator " " w.db)
block rep/walls/walls5.dat 0 | awk '{ print $1, $3, $4, $22, $24, $13, $19 }' | sort -n >w_file.txt
sqlite3 "${Q[@]}" "SELECT job_id, mu_t_wall, mu_t_piston, mu_mob_plates, mu_mob_piston, Kz, sigmaT
  FROM summary WHERE job_id <= 5 ORDER BY job_id" >w_db.txt
check "walls5.dat: walls, mobilised friction, K_z, sigma_T of jobs 1-5 (the reference in, job 6 out)" \
  same_numbers w_file.txt w_db.txt
check_eq "classes: plates = piston, smooth plates, smooth piston, other D, reference" \
  "$(block rep/walls/walls5.dat 0 | sort -n | awk '{ printf "%s ", $2 }')" "0 1 2 3 0 "
"$G" report --db w.db --sweep smooth-i --out rep-i >/dev/null 2>rep-i.err
check_eq "report --sweep smooth-i: exit 0" "$?" 0
check_eq "the implicit sweep's reference is the implicit rough job of its cell, not the explicit one" \
  "$(block rep-i/walls/walls5.dat 0 | awk '{ print $1 }' | sort -n | tr '\n' ' ')" "7 8 "
block rep/walls/walls4.dat 0 | awk '$3 == 0.4 { print $21 } ' >p_pred.txt
block rep/walls/walls4.dat 0 | awk '$3 == 0.4 { print $30 } ' >p_paper.txt
check "rough plates: the paper's sigma_T is the prediction with mu_w" same_numbers p_pred.txt p_paper.txt

# 3. a sweep without wall friction
"$G" report --db w.db --sweep rough --out rough >/dev/null 2>rough.err
check_eq "report --sweep rough: exit 0" "$?" 0
check "no walls' page" test ! -e rough/walls
check "no link to one" sh -c '! grep -q walls/index.html rough/index.html'

# 4. read-only
check_eq "the database is unchanged (opened read-only)" "$(sum_db)" "$before"
finish
