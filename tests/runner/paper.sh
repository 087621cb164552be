# paper.sh: grainpress report --paper on synthetic summary rows.  Three
# seeds of the base case with known K_y, K_z, nu_m, a D = 2 job, a probe of
# the model (mu_r_wall = 2e-3) and a job whose plug stopped short: the table
# aggregates the reference jobs across seeds (mean, std, n), leaves out the
# probe always and the short plug unless --min-plug 0, judges agreement,
# fits the trend in D, and writes paper.md and paper.html with --out.  Bad
# usage and a missing database write nothing.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_paper
B=(--set D=5 --set W=5 --set phi0=0.5 --set I=0.01)
"$G" enqueue --db p.db "${B[@]}" --set seed=1,2,3,4 >/dev/null 2>enq.log
"$G" enqueue --db p.db "${B[@]}" --set seed=1 --set mu_r_wall=2e-3 >/dev/null 2>>enq.log
"$G" enqueue --db p.db --set D=2 --set W=12.5 --set phi0=0.5 --set I=0.01 >/dev/null 2>>enq.log
"$G" enqueue --db p.db "${B[@]}" --set seed=1 --set integrator=implicit_damping >/dev/null 2>>enq.log
check_eq "seven jobs" "$(q p.db "SELECT count(*) FROM jobs")" 7
ids() { q p.db "SELECT id FROM jobs WHERE $1 ORDER BY id" | tr '\n' ' '; }
read -r j1 j2 j3 j4 <<<"$(ids "D = 5 AND mu_r_wall = 1 AND integrator = 'explicit'")"
probe=$(ids "mu_r_wall < 1")
d2=$(ids "D = 2")
impl=$(ids "integrator = 'implicit_damping'")
summ() { # ID Ky Ky_std Kz nu_m theta L_direct_max
  sqlite3 p.db "UPDATE jobs SET state = 'done' WHERE id = $1;
    INSERT INTO summaries (job_id, Ky, Ky_std, Kz, Kz_std, nu_m, theta_deg, L_direct_max,
                           n_samples, max_overlap)
    VALUES ($1, $2, $3, $4, 0.05, $5, $6, $7, 10, 0.004)"
}
summ "$j1" 0.6 0.05 0.50 0.57 6 55
summ "$j2" 0.7 0.05 0.60 0.58 7 55
summ "$j3" 0.8 0.05 0.70 0.59 8 55
summ "$j4" 3.0 0.05 3.00 0.90 40 30 # plug to 6 D: outside the 10 D window
summ "$probe" 5.0 0.05 5.00 0.99 50 55
summ "$d2" 0.7 0.05 0.60 0.50 4 25
summ "$impl" 0.9 0.05 0.40 0.56 5 55

"$G" report --paper --db p.db --out rep >t.md 2>t.err
check_eq "exit 0" "$?" 0
ky() { grep -F "| $1 |" "$2" | head -1; }
ky "K_y, D >= 2" t.md >ky.line
check_match "K_y: the three base seeds and D = 2 (n 4), not the probe nor the short plug" \
  ky.line "\| 0\.7 \+- 0\.082 \(4\) \| 0\.05 \| yes \|"
ky "K_z measured, D >= 2" t.md >kz.line
check_match "K_z: mean 0.6 over 4 jobs, 2 sigma from 0.58" kz.line "\| 0\.6 \+- 0\.082 \(4\) \|.*\| yes \|"
ky "nu_m grows with D" t.md >nu.line
check_match "nu_m by D: the levels and their means" nu.line "2: 0\.5 \(1\); 5: 0\.58 \+- 0\.01 \(3\)"
check_match "nu_m grows with D: yes" nu.line "\| yes \|$"
ky "theta (deg), quasi-static" t.md >th.line
check_match "theta range 4 - 8 in 2 - 18" th.line "\| 4 - 8, mean 6\.25 \(4\) \|.*\| yes \|"
ky "K_y, I >= 1" t.md >fast.line
check_match "a row without jobs says so" fast.line "\| - \| - \| no jobs \|$"
check "paper.md is the printed table" cmp -s t.md rep/paper.md
check_match "paper.html holds the table" rep/paper.html "<td>K_y, D &gt;= 2</td>"

"$G" report --paper --db p.db --min-plug 0 >t0.md 2>/dev/null
ky "K_y, D >= 2" t0.md >ky0.line
check_match "--min-plug 0 takes the short plug too (n 5), still not the probe" ky0.line \
  "\| 1\.16 \+- 1 \(5\) \|"

"$G" report --paper --db p.db --integrator implicit_damping >ti.md 2>/dev/null
check_eq "--integrator implicit_damping: exit 0" "$?" 0
ky "K_y, D >= 2" ti.md >kyi.line
check_match "it takes the implicit_damping job alone (n 1)" kyi.line "\| 0\.9 \(1\) \|"
check_match "and says so below the table" ti.md "implicit_damping integration at its default dt"

digest() { cat p.db p.db-wal 2>/dev/null | sha256sum; }
before=$(digest)
"$G" report --paper --db p.db --integrator verlet >/dev/null 2>i.err
check_eq "--integrator verlet: exit 2" "$?" 2
check_match "the error names the value and the choices" i.err "'verlet': must be explicit or implicit_damping"
"$G" report --db p.db --sweep x --integrator explicit --out y >/dev/null 2>ip.err
check_eq "--integrator without --paper: exit 2" "$?" 2
check_match "the usage error names the rule" ip.err "--integrator goes with --paper"
"$G" report --paper --job 1 --db p.db >/dev/null 2>u.err
check_eq "--paper with --job: exit 2" "$?" 2
check_match "the usage error names the rule" u.err "--paper goes without --job"
"$G" report --db p.db --sweep x --min-plug 3 --out y >/dev/null 2>m.err
check_eq "--min-plug without --paper: exit 2" "$?" 2
"$G" report --paper --db p.db --min-plug -1 >/dev/null 2>n.err
check_eq "--min-plug -1: exit 2" "$?" 2
check_match "the error names the option and range" n.err "--min-plug.*\[0, 1e5\]"
"$G" report --paper --db missing.db --out none >/dev/null 2>x.err
check_eq "a missing database: exit 3" "$?" 3
check "nothing written for a missing database" test ! -e none -a ! -e missing.db
check_eq "the database is unchanged" "$(digest)" "$before"
finish
