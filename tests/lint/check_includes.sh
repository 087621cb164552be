#!/bin/sh
# check_includes.sh: the import rules of engine/ and runner/, checked from
# the source.  It reads every .c and .h below engine/ and runner/ of a tree
# and fails (exit 1) on
#   arrow    an #include "..." that reaches into a room the file's room may
#            not use (upward or sideways in the ROOMS table below);
#   cycle    a circle of imports: between rooms, between modules (a module
#            is a .c/.h pair with the same stem in one folder, or a file
#            without its pair), or between files (a.h includes b.h includes
#            a.h);
#   unresolved  an #include "..." that names no file of the tree (and is not
#            one of the headers the build generates).
# An import is an #include "..." or a use: a file that names a function or
# variable defined (not static) in another module's .c depends on that
# module, whichever header declared it -- so a header that declares another
# file's functions cannot hide a circle.
# Not here: <system> headers, comments and strings (stripped first), and
# whether a file compiles (the compiler's job).
#
# Usage: check_includes.sh [-a ALLOW] [-g file|module|room] [ROOT]
#   ROOT   the source tree (default: the repository this script is in)
#   ALLOW  known violations, one per line as this script prints them after
#          "arrow " or "cycle " (default: known_cycles next to this script;
#          -a /dev/null allows nothing).  Every entry must still be found:
#          an entry that no longer matches fails too, so the list shrinks as
#          the code is fixed and cannot hide a new circle.
#   -g     also print every edge of that graph, with the first reason found
#          (to see what a circle or a planned move would touch).
# Output: one line per violation (indented lines say why), then a summary;
# exit 0 when everything found is allowed, 1 when not, 2 on a usage error.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
allow=$here/known_cycles
graph=
while getopts a:g: opt; do
  case $opt in
    a) allow=$OPTARG ;;
    g) graph=$OPTARG ;;
    *) echo "usage: $0 [-a ALLOW] [-g file|module|room] [ROOT]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -le 1 ] || { echo "usage: $0 [-a ALLOW] [-g file|module|room] [ROOT]" >&2; exit 2; }
case $graph in ''|file|module|room) ;; *) echo "$0: -g $graph: must be file, module or room" >&2; exit 2 ;; esac
root=${1:-$here/../..}
[ -d "$root/engine" ] || { echo "$0: $root has no engine/ folder" >&2; exit 2; }
case $allow in /*) ;; *) allow=$PWD/$allow ;; esac
[ -r "$allow" ] || { echo "$0: allow-list $allow cannot be read" >&2; exit 2; }

# The rooms, top to bottom: name, its folders (or single files, comma
# separated), the rooms below it that it may use.  A file belongs to the row
# that names it, else to the row whose folder is the longest prefix of its
# folder.  engine/include/grainpress is the engine's public API, which every
# room may include; base is the allocator and the error messages behind
# grainpress/alloc.h and error.h, which every room calls.  The runner's
# rooms: cli on top; report, cluster and jobs below it (cluster may use
# jobs); queue; util (files, exit codes) at the bottom.
ROOMS='
api      engine/include/grainpress
io       engine/src/io                          run observe model api base
run      engine/src                             observe model api base
observe  engine/src/observe                     model api base
model    engine/src/model                       api base
base     engine/src/alloc.c,engine/src/error.c  api
cli      runner/cli                             report cluster jobs queue util api
report   runner/report                          queue util api
cluster  runner/cluster                         jobs queue util api
jobs     runner/jobs                            queue util api
queue    runner/queue                           util api
util     runner/util                            api
'
# Where #include "x" looks after the including file's own folder, in order
# (the -I folders of engine/CMakeLists.txt and runner/CMakeLists.txt).
INCLUDE_ROOTS='engine/include engine/src runner'
# Headers written at build time, not in the tree.
GENERATED='gp_revision.h'

cd "$root"
files=$(find engine runner -type f -name '*.[ch]' | LC_ALL=C sort)
[ -n "$files" ] || { echo "$0: no .c or .h files below $root/engine or runner" >&2; exit 2; }

# The program: strip() (comments and literals out) from strip.awk, which
# check_prints.sh reads too, then this.
# shellcheck disable=SC2086 # the file list is split on purpose (no blanks in names)
LC_ALL=C awk -v rooms_txt="$ROOMS" -v roots_txt="$INCLUDE_ROOTS" -v generated_txt="$GENERATED" \
    -v allow_file="$allow" -v show="$graph" -v sq="'" "$(cat "$here/strip.awk")"'
function die(msg) { print "check_includes: " msg > "/dev/stderr"; bad_input = 1; exit 2 }

# ---- small helpers (POSIX awk: no sort, no arrays of arrays) ----
function dirname(p,   i) { i = match(p, /\/[^\/]*$/); return i ? substr(p, 1, i - 1) : "." }
function basename(p) { sub(/.*\//, "", p); return p }
function stem(p) { sub(/\.[ch]$/, "", p); return p }
function normpath(p,   n, parts, out, m, i) {
  n = split(p, parts, "/"); m = 0
  for (i = 1; i <= n; i++) {
    if (parts[i] == "" || parts[i] == ".") continue
    if (parts[i] == ".." && m > 0 && out[m] != "..") { m--; continue }
    out[++m] = parts[i]
  }
  p = ""
  for (i = 1; i <= m; i++) p = p (i > 1 ? "/" : "") out[i]
  return p
}
function sort_arr(a, n,   i, j, t) { # sort a[1..n] (insertion sort: n is small)
  for (i = 2; i <= n; i++) {
    t = a[i]
    for (j = i - 1; j >= 1 && a[j] > t; j--) a[j + 1] = a[j]
    a[j + 1] = t
  }
}
function sorted_words(s,   a, n, i, out) {
  n = split(s, a, " "); sort_arr(a, n); out = ""
  for (i = 1; i <= n; i++) if (i == 1 || a[i] != a[i - 1]) out = out (out == "" ? "" : " ") a[i]
  return out
}
function room_of(f,   d) { # the row naming the file, else the longest folder prefix
  if (f in room_at) return room_at[f]
  for (d = dirname(f); ; d = dirname(d)) {
    if (d in room_at) return room_at[d]
    if (d == "." || d == "") return ""
  }
}

BEGIN {
  nrooms = split(rooms_txt, lines, "\n")
  for (i = 1; i <= nrooms; i++) {
    n = split(lines[i], w, " ")
    if (n == 0) continue
    if (w[1] in room_dir) die("room " w[1] " twice in the table")
    room_dir[w[1]] = w[2]; room_list[++nroom] = w[1]
    nd = split(w[2], dirs, ",")
    for (k = 1; k <= nd; k++) {
      if (dirs[k] in room_at) die(dirs[k] " in two rooms of the table")
      room_at[dirs[k]] = w[1]
    }
    for (k = 3; k <= n; k++) may[w[1], w[k]] = 1
  }
  for (i = 1; i <= nroom; i++)
    for (j = 1; j <= nroom; j++)
      if ((room_list[i], room_list[j]) in may && !(room_list[j] in room_dir))
        die("room " room_list[i] " may use " room_list[j] ", which is not in the table")
  table_is_an_order()
  nroots = split(roots_txt, roots, " ")
  split(generated_txt, g, " "); for (k in g) generated[g[k]] = 1
  for (i = 1; i < ARGC; i++) isfile[ARGV[i]] = 1
}

# The table must be an order: peel off rooms that use no room left; a room
# never peeled off is on a circle of the table itself, or uses one.
function table_is_an_order(   left, changed, i, j, r, busy, rest) {
  for (i = 1; i <= nroom; i++) left[room_list[i]] = 1
  do {
    changed = 0
    for (i = 1; i <= nroom; i++) {
      r = room_list[i]
      if (!(r in left)) continue
      busy = 0
      for (j = 1; j <= nroom; j++) if ((room_list[j] in left) && ((r, room_list[j]) in may)) busy = 1
      if (!busy) { delete left[r]; changed = 1 }
    }
  } while (changed)
  rest = ""
  for (i = 1; i <= nroom; i++) if (room_list[i] in left) rest = rest " " room_list[i]
  if (rest != "") die("the ROOMS table is not an order: these rooms are on a circle of it or use one:" rest)
}

# ---- read one file: its includes, its definitions, the names it uses ----
FNR == 1 {
  if (NR > 1) end_file()
  file = FILENAME; nfiles++; file_list[nfiles] = file
  r = room_of(file)
  if (r == "") die(file ": in no room of the table (add its folder)")
  room[file] = r; mod[file] = stem(file); nin[r]++
  incomment = 0; depth = 0; stmt = ""; infunc = 0; pp = 0
}
{
  raw = $0
  startcomment = incomment
  code = strip($0)
  if (pp || code ~ /^[ \t]*#/) { # a preprocessor line (and its continuations)
    pp = (code ~ /\\[ \t]*$/)
    if (!startcomment && raw ~ /^[ \t]*#[ \t]*include[ \t]*"/) {
      t = raw; sub(/^[ \t]*#[ \t]*include[ \t]*"/, "", t); sub(/".*/, "", t)
      ninc++; inc_file[ninc] = file; inc_line[ninc] = FNR; inc_name[ninc] = t
    } else uses(code)
    next
  }
  scan(code)
}
END {
  if (bad_input) exit 2
  if (NR > 0) end_file()
  resolve()
  check_arrows()
  cycles_of("file", nf_nodes, f_node)
  cycles_of("module", nm_nodes, m_node)
  cycles_of("room", nr_nodes, r_node)
  report()
}

# Braces: text at depth 0 builds declarations and definitions; names inside
# braces (bodies, initialisers) are uses.
function scan(s,   i, n, c, inner) {
  n = length(s); inner = ""
  for (i = 1; i <= n; i++) {
    c = substr(s, i, 1)
    if (c == "{") {
      if (depth == 0) { if (is_function(stmt)) { infunc = 1 } else stmt = stmt "{}" }
      depth++; inner = inner " "
    } else if (c == "}") {
      depth--; inner = inner " "
      if (depth < 0) die(file ":" FNR ": unbalanced braces")
      if (depth == 0 && infunc) { stmt = ""; infunc = 0 }
    } else if (depth == 0) {
      if (c == ";") { variable(stmt); stmt = "" } else stmt = stmt c
    } else inner = inner c
  }
  if (depth == 0) stmt = stmt " "
  uses(inner)
}

function clean_decl(s) {
  gsub(/__attribute__[ \t]*\(\(([^()]|\([^()]*\))*\)\)/, " ", s)
  gsub(/[ \t]+/, " ", s); sub(/^ /, "", s)
  return s
}

# stmt is the head of a function definition: note the name of one not static.
function is_function(s,   name) {
  s = clean_decl(s)
  if (index(s, "(") == 0 || s ~ /^typedef /) return 0
  if (index(s, "=") && index(s, "=") < index(s, "(")) return 0
  if (s ~ /(^| )static /) return 1
  if (!match(s, /[A-Za-z_][A-Za-z0-9_]*\(/)) return 1
  define(substr(s, RSTART, RLENGTH - 1))
  return 1
}

# stmt ended by ";" at depth 0: a variable defined here (not static, not
# extern, in a .c) is a definition others may use.
function variable(s,   t) {
  if (file !~ /\.c$/) return
  s = clean_decl(s)
  if (s ~ /^(static|extern|typedef) / || s ~ /(^| )static / || s == "") return
  t = s; sub(/[=[].*/, "", t)
  if (index(t, "(")) return # a prototype (or a function pointer)
  if (s ~ /^(struct|union|enum) [A-Za-z_0-9]+ *(\{\})? *$/) return
  if (match(t, /[A-Za-z_][A-Za-z0-9_]*[ ]*$/)) {
    t = substr(t, RSTART, RLENGTH); sub(/ +$/, "", t); define(t)
  }
}

function define(name) {
  if (file !~ /\.c$/) return
  if ((name in def_file) && def_file[name] != file) ambiguous[name] = 1
  else def_file[name] = file
}

function uses(s,   t) {
  while (match(s, /[A-Za-z_][A-Za-z0-9_]*/)) {
    t = substr(s, RSTART, RLENGTH); s = substr(s, RSTART + RLENGTH)
    if (!((file, t) in used)) { used[file, t] = FNR; use_list[file] = use_list[file] " " t }
  }
}

function end_file() {
  if (depth != 0) die(file ": unbalanced braces (depth " depth " at the end)")
  if (incomment) die(file ": unterminated comment")
}

# ---- the graphs ----
function resolve(   i, f, t, cand, k, dst) {
  for (i = 1; i <= ninc; i++) {
    f = inc_file[i]; t = inc_name[i]; dst = ""
    cand = normpath(dirname(f) "/" t)
    if (cand in isfile) dst = cand
    for (k = 1; dst == "" && k <= nroots; k++) {
      cand = normpath(roots[k] "/" t)
      if (cand in isfile) dst = cand
    }
    where = f ":" inc_line[i] " includes \"" t "\""
    if (dst == "") {
      if (!(basename(t) in generated))
        add_violation("unresolved " f ":" inc_line[i] " \"" t "\"", "no file of the tree (looked in " dirname(f) " and " roots_txt ")")
      continue
    }
    inc_dst[i] = dst
    edge("file", f, dst, where)
    edge("module", mod[f], mod[dst], where)
    edge("room", room[f], room[dst], where)
  }
  for (i = 1; i <= nfiles; i++) {
    f = file_list[i]
    n = split(use_list[f], names, " ")
    for (k = 1; k <= n; k++) {
      t = names[k]
      if (!(t in def_file) || (t in ambiguous)) continue
      dst = def_file[t]
      if (mod[dst] == mod[f]) continue
      where = f ":" used[f, t] " uses " t " (defined in " dst ")"
      edge("module", mod[f], mod[dst], where)
      edge("room", room[f], room[dst], where)
    }
  }
}

# An edge of graph g (file, module, room), with the first reason seen.
function edge(g, a, b, why,   arr) {
  if (a == b && g != "file") return
  if (!((g, a) in node)) add_node(g, a)
  if (!((g, b) in node)) add_node(g, b)
  if ((g, a, b) in why_edge) return
  why_edge[g, a, b] = why
  edge_list[++nedges] = g " " a " -> " b ": " why
  adj[g, a, ++nadj[g, a]] = b
}
function add_node(g, v) {
  node[g, v] = 1
  if (g == "file") f_node[++nf_nodes] = v
  else if (g == "module") m_node[++nm_nodes] = v
  else r_node[++nr_nodes] = v
}

function check_arrows(   i, f, d) {
  for (i = 1; i <= ninc; i++) {
    if (!(i in inc_dst)) continue
    f = inc_file[i]; d = inc_dst[i]
    if (room[f] == room[d] || ((room[f], room[d]) in may)) continue
    add_violation("arrow " f " -> " d, f ":" inc_line[i] " includes \"" inc_name[i] "\": room " room[f] " (" room_dir[room[f]] ") may not use room " room[d] " (" room_dir[room[d]] ")" may_text(room[f]))
  }
}
function may_text(r,   i, s) {
  s = ""
  for (i = 1; i <= nroom; i++) if ((r, room_list[i]) in may) s = s " " room_list[i]
  return s == "" ? "; it may use no other room" : "; it may use" s
}

# Tarjan: the strongly connected components of graph g with more than one
# node (or a file including itself) are its circles.
function cycles_of(g, n, nodes,   i, v) {
  G = g; tidx = 0; sp = 0
  split("", ix); split("", low); split("", onst)
  for (i = 1; i <= n; i++) { v = nodes[i]; if (!(v in ix)) strong(v) }
}
function strong(v,   k, w, comp, members, m) {
  ix[v] = low[v] = ++tidx; stk[++sp] = v; onst[v] = 1
  for (k = 1; k <= nadj[G, v]; k++) {
    w = adj[G, v, k]
    if (!(w in ix)) { strong(w); if (low[w] < low[v]) low[v] = low[w] }
    else if (onst[w] && ix[w] < low[v]) low[v] = ix[w]
  }
  if (low[v] != ix[v]) return
  members = ""; m = 0
  do { w = stk[sp--]; delete onst[w]; members = members " " w; m++; incomp[w] = v } while (w != v)
  if (m > 1 || ((G, v, v) in why_edge)) circle(G, sorted_words(members))
}

# One circle: its members, the shortest way round from the first, and every
# edge between members with its reason.
function circle(g, members,   n, mem, i, j, a, b, why, path) {
  n = split(members, mem, " ")
  why = "circle: " shortest_round(g, mem[1], members)
  for (i = 1; i <= n; i++)
    for (j = 1; j <= n; j++)
      if ((g, mem[i], mem[j]) in why_edge)
        why = why "\n" mem[i] " -> " mem[j] ": " why_edge[g, mem[i], mem[j]]
  add_violation("cycle " g " " members, why)
}
function shortest_round(g, s, members,   inset, q, head, tail, prev, v, k, w, path, mem, n, i) {
  n = split(members, mem, " "); for (i = 1; i <= n; i++) inset[mem[i]] = 1
  head = 1; tail = 0
  for (k = 1; k <= nadj[g, s]; k++) {
    w = adj[g, s, k]
    if (w == s) return s " -> " s
    if ((w in inset) && !(w in prev)) { prev[w] = s; q[++tail] = w }
  }
  while (head <= tail) {
    v = q[head++]
    for (k = 1; k <= nadj[g, v]; k++) {
      w = adj[g, v, k]
      if (w == s) {
        path = s
        for (; v != s; v = prev[v]) path = v " -> " path
        return s " -> " path
      }
      if ((w in inset) && !(w in prev)) { prev[w] = v; q[++tail] = w }
    }
  }
  return s
}

function add_violation(key, why) { nviol++; viol_key[nviol] = key; viol_why[key] = why }

function report(   i, n, line, k, keys, nbad, nok, nstale, w, nw, j, s, e, ne) {
  if (show != "") {
    ne = 0
    for (i = 1; i <= nedges; i++)
      if (index(edge_list[i], show " ") == 1) e[++ne] = substr(edge_list[i], length(show) + 2)
    sort_arr(e, ne)
    for (i = 1; i <= ne; i++) print show " edge " e[i]
  }
  while ((getline line < allow_file) > 0) {
    sub(/[ \t]+$/, "", line)
    if (line ~ /^[ \t]*(#|$)/) continue
    allowed[line] = 1
  }
  n = 0
  for (i = 1; i <= nviol; i++) keys[++n] = viol_key[i]
  sort_arr(keys, n)
  nbad = nok = 0
  for (i = 1; i <= n; i++) {
    k = keys[i]
    if (i > 1 && k == keys[i - 1]) continue
    if (k in allowed) { nok++; found[k] = 1; print k "   [known: " allow_file "]" }
    else { nbad++; print k }
    nw = split(viol_why[k], w, "\n")
    for (j = 1; j <= nw; j++) print "    " w[j]
  }
  nstale = 0
  for (k in allowed) if (!(k in found)) stale[++nstale] = k
  sort_arr(stale, nstale)
  for (i = 1; i <= nstale; i++)
    print "stale " stale[i] "\n    in " allow_file " but no longer found: remove the line"
  s = ""
  for (i = 1; i <= nroom; i++) if (room_list[i] in nin) s = s " " room_list[i] " " nin[room_list[i]]
  s = nfiles " files, " ninc " includes; files per room:" s
  print "check_includes: " s
  print "check_includes: " nbad " violation(s), " nok " known (" allow_file "), " nstale " stale known entr" (nstale == 1 ? "y" : "ies")
  exit (nbad + nstale > 0)
}
' $files
