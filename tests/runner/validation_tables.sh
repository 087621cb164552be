# validation_tables.sh: the generated tables of docs/validation.md are what
# their commands print from the committed databases (tables.sh --check),
# and the check fails on a table edited by hand, on a block without its end
# line and on a command other than grainpress and sqlite3 (copies of the
# document; the committed one is never written).
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_validation_tables
T="$SRC/docs/validation/tables.sh"
DOC="$SRC/docs/validation.md"
bash "$T" "$G" --check >check.out 2>check.err
check_eq "docs/validation.md's tables as their commands print them" "$?" 0
check_match "it checked at least one table" check.out ' [1-9][0-9]* generated table'
cp "$DOC" doc.md
# a hand edit inside the first generated table: its second line changes
awk '/^<!-- generated: / && !done { print; getline; print "| edited by hand |"; done = 1; next }
     { print }' "$DOC" >edited.md
check_eq "the edit landed" "$(cmp -s doc.md edited.md; echo $?)" 1
bash "$T" "$G" --check edited.md >/dev/null 2>edit.err
check_eq "a table edited by hand fails the check" "$?" 1
check_match "and the diff names the edit" edit.err 'edited by hand'
check "the edited copy is left as it was" grep -q 'edited by hand' edited.md
grep -v '^<!-- end of generated -->' "$DOC" >noend.md
awk '{ print } /^<!-- end of generated -->/ && !done { done = 1; print "<!-- generated: rm -rf x -->"; print "<!-- end of generated -->" }' "$DOC" >other.md
cp noend.md noend.before
bash "$T" "$G" noend.md >/dev/null 2>&1
check "a block without its end line is refused" [ $? -ne 0 ]
check "and the document is left as it was" cmp -s noend.md noend.before
bash "$T" "$G" --check other.md >/dev/null 2>other.err
check "a command other than grainpress and sqlite3 is refused" [ $? -ne 0 ]
check_match "by name" other.err 'only grainpress and sqlite3'
check "the committed document is unchanged" cmp -s doc.md "$DOC"
finish
