# validation_export.sh: docs/validation/export.sh --split and import.sh on
# the committed paper-windows campaign (its main file and its per-sweep
# parts).  import.sh makes a campaign database of them; export.sh --split of
# that database and import.sh again give back every row of every table; the
# main file keeps each job's first and last profile only, each part one
# sweep's jobs; a part thinned to fit a smaller size keeps the profiles of
# its first, last and every k-th sample; bad input changes nothing.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_validation_export
EX="$SRC/docs/validation/export.sh"
IM="$SRC/docs/validation/import.sh"
MAIN="$SRC/docs/validation/paper-windows.db"
dump() { q "$1" .dump | sort | md5sum; } # DB: its rows, in no order

"$IM" src.db "$MAIN" >im.out 2>im.err
check_eq "import.sh of the committed files" "$?" 0
nparts=$(find "${MAIN%.db}" -name '*.db' | wc -l)
check_eq "takes every part" "$(cat im.out)" "src.db: $MAIN and $nparts parts"
check "and there is more than one" [ "$nparts" -ge 2 ]
check_eq "the campaign database holds every part's profile rows" \
  "$(q src.db "SELECT count(*) FROM profile_data")" \
  "$(for p in "${MAIN%.db}"/*.db; do q "$p" "SELECT count(*) FROM profile_data"; done |
     awk '{ n += $1 } END { print n }')"
chmod u+w src.db
# One done job without a sweep, for the part "_".
nosweep=$(q src.db "SELECT min(id) FROM jobs WHERE state = 'done'")
q src.db "UPDATE jobs SET sweep = '' WHERE id = $nosweep"
sweeps=$(q src.db "SELECT DISTINCT j.sweep FROM jobs j WHERE j.sweep != ''
  AND EXISTS (SELECT 1 FROM profile_data p WHERE p.job_id = j.id) ORDER BY 1")

"$EX" --split src.db out/pw.db 100 >ex.out 2>ex.err
check_eq "export.sh --split" "$?" 0
check_eq "one line per file, k = 1 when everything fits" "$(cat ex.out)" \
  "$(for s in $sweeps; do echo "out/pw/$s.db 1"; done; echo "out/pw/_.db 1"; echo "out/pw.db 1")"
check_eq "the main file: no job has a profile of a sample between its first and last" \
  "$(q out/pw.db "SELECT count(*) FROM profile_data p JOIN sample_data d USING (job_id, step)
     WHERE d.idx != 0 AND d.idx < (SELECT max(idx) FROM sample_data e WHERE e.job_id = d.job_id)")" 0
check_eq "but each job with profiles has its first and its last" \
  "$(q out/pw.db "SELECT count(DISTINCT job_id || '/' || step) FROM profile_data")" \
  "$(q src.db "SELECT count(*) FROM sample_data d WHERE EXISTS (SELECT 1 FROM profile_data p
       WHERE p.job_id = d.job_id AND p.step = d.step) AND (d.idx = 0 OR d.idx =
       (SELECT max(idx) FROM sample_data e WHERE e.job_id = d.job_id))")"
for t in jobs events sample_data summaries; do
  check_eq "the main file holds every row of $t" "$(q out/pw.db "SELECT count(*) FROM $t")" \
    "$(q src.db "SELECT count(*) FROM $t")"
done
for s in $sweeps; do
  check_eq "part $s holds its sweep's jobs alone" \
    "$(q "out/pw/$s.db" "SELECT group_concat(id) FROM (SELECT id FROM jobs ORDER BY id)")" \
    "$(q src.db "SELECT group_concat(id) FROM (SELECT id FROM jobs WHERE sweep = '$s' ORDER BY id)")"
done
check_eq "part _ holds the job without a sweep" \
  "$(q out/pw/_.db "SELECT group_concat(id) FROM jobs")" "$nosweep"
check_eq "its samples and profiles" \
  "$(q out/pw/_.db "SELECT (SELECT count(*) FROM sample_data) || '/' || (SELECT count(*) FROM profile_data)")" \
  "$(q src.db "SELECT (SELECT count(*) FROM sample_data WHERE job_id = $nosweep) || '/' ||
                      (SELECT count(*) FROM profile_data WHERE job_id = $nosweep)")"
"$IM" back.db out/pw.db >/dev/null 2>im2.err
check_eq "import.sh of the split files" "$?" 0
check_eq "gives back every row of every table" "$(dump back.db)" "$(dump src.db)"
"$EX" src.db whole.db 100 >whole.out 2>&1
check_eq "export.sh without --split: one whole file, k = 1" "$(cat whole.out)" 1
check_eq "every row" "$(dump whole.db)" "$(dump src.db)"

# A size the largest part does not fit whole.
big=$(for s in $sweeps; do printf '%s %s\n' "$(stat -c %s "out/pw/$s.db")" "$s"; done | sort -n | tail -1)
bigsweep=${big#* }
mb=$(( ${big%% *} / 1048576 / 2 ))
check "the largest part is at least 2 MB" [ "$mb" -ge 1 ]
"$EX" --split src.db thin/pw.db "$mb" >thin.out 2>thin.err
check_eq "export.sh --split at $mb MB" "$?" 0
k=$(awk -v f="thin/pw/$bigsweep.db" '$1 == f { print $2 }' thin.out)
check "part $bigsweep thinned (k = $k)" [ "${k:-1}" -ge 2 ]
check "to at most $mb MB" [ "$(stat -c %s "thin/pw/$bigsweep.db")" -le $((mb * 1048576)) ]
check_eq "keeping the profiles of the first, the last and every k-th sample alone" \
  "$(q "thin/pw/$bigsweep.db" "SELECT count(*) FROM profile_data p JOIN sample_data d USING (job_id, step)
     WHERE d.idx % $k != 0 AND d.idx < (SELECT max(idx) FROM sample_data e WHERE e.job_id = d.job_id)")" 0
check_eq "and all of them" \
  "$(q "thin/pw/$bigsweep.db" "SELECT count(*) FROM profile_data")" \
  "$(q src.db "SELECT count(*) FROM profile_data p JOIN sample_data d USING (job_id, step)
     JOIN jobs j ON j.id = p.job_id WHERE j.sweep = '$bigsweep' AND (d.idx % $k = 0
       OR d.idx = (SELECT max(idx) FROM sample_data e WHERE e.job_id = d.job_id))")"
check_eq "and every sample" "$(q "thin/pw/$bigsweep.db" "SELECT count(*) FROM sample_data")" \
  "$(q src.db "SELECT count(*) FROM sample_data d JOIN jobs j ON j.id = d.job_id WHERE j.sweep = '$bigsweep'")"

# The thinned files exported again from a campaign database imported from
# them (a new machine): the same rows, so the same files, byte for byte,
# though the part now fits without thinning (another header change counter).
md5sum thin/pw.db thin/pw/*.db >thin.md5
"$IM" thin-back.db thin/pw.db >/dev/null 2>thin-back.err
"$EX" --split thin-back.db thin/pw.db "$mb" >thin2.out 2>thin2.err
check_eq "export.sh of the imported thinned files" "$?" 0
check_eq "part $bigsweep now fits whole" \
  "$(awk -v f="thin/pw/$bigsweep.db" '$1 == f { print $2 }' thin2.out)" 1
check "and every file is left byte for byte" md5sum --quiet -c thin.md5

# Bad input: an error naming it, a non-zero exit, nothing written.
"$EX" --split src.db bad/pw.db 1x >bad.out 2>bad.err
check_eq "MAX_MB 1x: exit 2" "$?" 2
check_match "naming it" bad.err "MAX_MB .*'1x'"
cp src.db slash.db
q slash.db "UPDATE jobs SET sweep = 'a/b' WHERE id = (SELECT max(id) FROM jobs)"
"$EX" --split slash.db bad/pw.db >bad.out 2>bad.err
check_eq "a sweep 'a/b': exit 2" "$?" 2
check_match "naming it" bad.err "sweep 'a/b' is not a file name"
check "and nothing written" [ ! -e bad ]
"$EX" --split src.db tiny/pw.db 0 >bad.out 2>bad.err
check_eq "a size nothing fits: exit 1" "$?" 1
check "and nothing written" [ ! -e tiny ]
"$IM" back.db out/pw.db >bad.out 2>bad.err
check_eq "import.sh onto an existing database: exit 2" "$?" 2
check_eq "which is left as it was" "$(dump back.db)" "$(dump src.db)"
q "out/pw/$bigsweep.db" "UPDATE jobs SET hash = 'x' || hash WHERE id = (SELECT min(id) FROM jobs)"
"$IM" stray.db out/pw.db >bad.out 2>bad.err
check_eq "import.sh of a part whose job is not the main file's: exit 1" "$?" 1
check_match "naming the part" bad.err "out/pw/$bigsweep.db: 1 of its jobs are not"
check "and nothing written" [ ! -e stray.db ]
finish
