# report_lib.sh: helpers of the report tests (sourced after lib.sh).
#   report_jobs DB ARGS...  enqueue the tiny report sweep (D = 2, 3 at W = 3,
#                           pushed fast to s = 12: about 100 grains, seconds)
#   png_ok FILE W H         a PNG (signature) of exactly W x H pixels
#   svg_ok FILE             well-formed XML (xmllint) whose root is <svg>
#   refs_exist DIR          every src= and href= of DIR/index.html names a
#                           file that exists and is not empty
#   img_size DIR NAME       "W H" of NAME.png as index.html declares it
#   block FILE K            block K of a gnuplot data file (blocks separated
#                           by two blank lines; comments dropped)
#   same_numbers A B        two whitespace tables, equal shape, numbers equal
#                           to 1e-12 relative (NaN = NaN); prints the first
#                           difference

# The tiny sweep: job 1 D = 2, job 2 D = 3, both with snapshots.
TINY=(--set W=3 --set phi0=0.5 --set I=0.3 --set t_settle=1 --set s_max=12)
report_jobs() { # DB [extra --set ...]
  local db=$1
  shift
  "$G" enqueue --db "$db" --set D=2,3 "${TINY[@]}" --set sweep=tiny \
    --set "snapshot_s=1, 3, 5, 7, 9, 11" "$@" >/dev/null 2>&1
}

png_ok() { # FILE W H
  [ -s "$1" ] || { say "     $1: missing or empty"; return 1; }
  local sig wh
  sig=$(od -An -tx1 -N8 "$1" | tr -d ' \n')
  [ "$sig" = 89504e470d0a1a0a ] || { say "     $1: not a PNG ($sig)"; return 1; }
  wh=$(od -An -tu1 -j16 -N8 "$1" |
    awk '{ printf "%d %d", $1*16777216 + $2*65536 + $3*256 + $4, $5*16777216 + $6*65536 + $7*256 + $8 }')
  [ "$wh" = "$2 $3" ] || { say "     $1: $wh pixels, expected $2 $3"; return 1; }
}

svg_ok() { # FILE
  [ -s "$1" ] || { say "     $1: missing or empty"; return 1; }
  xmllint --noout "$1" 2>&1 | head -3 | sed 's/^/     /'
  xmllint --noout "$1" 2>/dev/null || return 1
  xmllint --xpath 'local-name(/*)' "$1" 2>/dev/null | grep -qx svg ||
    { say "     $1: root element is not svg"; return 1; }
}

refs_exist() { # DIR
  local f bad=0
  [ -s "$1/index.html" ] || { say "     $1/index.html missing"; return 1; }
  for f in $(grep -o -E '(src|href)="[^"#]*"' "$1/index.html" | sed -E 's/^(src|href)="//; s/"$//'); do
    if [ ! -s "$1/$f" ]; then
      say "     $1/index.html refers to $f, which does not exist"
      bad=1
    fi
  done
  return $bad
}

img_size() { # DIR NAME: the width and height index.html gives NAME.png
  sed -n "s/.*<img src=\"$2.png\" width=\"\([0-9]*\)\" height=\"\([0-9]*\)\".*/\1 \2/p" "$1/index.html"
}

block() { # FILE K
  awk -v want="$2" 'BEGIN { b = 0; blank = 0; seen = 0 }
    /^#/ { next }
    /^[ \t]*$/ { blank++; next }
    { if (seen && blank >= 2) b++; blank = 0; seen = 1; if (b == want) print }' "$1"
}

same_numbers() { # A B
  awk 'NR == FNR { a[FNR] = $0; na = FNR; next }
    { nb = FNR
      if (!(FNR in a)) { printf "     row %d: only in the second: %s\n", FNR, $0; bad = 1; exit }
      n = split(a[FNR], x, /[ \t]+/); m = split($0, y, /[ \t]+/)
      if (n != m) { printf "     row %d: %d vs %d columns\n", FNR, n, m; bad = 1; exit }
      for (i = 1; i <= n; i++) {
        if (x[i] == "NaN" || y[i] == "NaN") {
          if (x[i] != y[i]) { printf "     row %d col %d: %s vs %s\n", FNR, i, x[i], y[i]; bad = 1; exit }
          continue
        }
        d = x[i] - y[i]; if (d < 0) d = -d
        s = x[i] < 0 ? -x[i] : x[i]
        if (d > 1e-12 * s && d > 1e-300) {
          printf "     row %d col %d: %s vs %s\n", FNR, i, x[i], y[i]; bad = 1; exit
        }
      } }
    END { if (!bad && na != nb) { printf "     %d rows vs %d\n", na, nb; bad = 1 }
          if (!bad && na == 0) { print "     no rows"; bad = 1 }
          exit bad }' "$1" "$2"
}
