# strip.awk: the C reader the lint checkers share (check_includes.sh,
# check_prints.sh put it before their own program).  strip(s): line s
# with comments and string/char literals out ("" and 0 stand in for
# literals).  A comment may span lines: the global incomment carries it
# to the next (reset it at each file's first line).  Needs sq, a single
# quote (awk -v sq="'").
function strip(s,   out, i, c, n, q) {
  out = ""; n = length(s); i = 1
  while (i <= n) {
    if (incomment) {
      q = index(substr(s, i), "*/")
      if (!q) return out
      i += q + 1; incomment = 0; out = out " "; continue
    }
    c = substr(s, i, 1)
    if (c == "/" && substr(s, i + 1, 1) == "*") { incomment = 1; i += 2; continue }
    if (c == "/" && substr(s, i + 1, 1) == "/") break
    if (c == "\"" || c == sq) {
      q = c; i++
      while (i <= n && substr(s, i, 1) != q) i += (substr(s, i, 1) == "\\") ? 2 : 1
      i++; out = out (q == "\"" ? "\"\"" : "0"); continue
    }
    out = out c; i++
  }
  return out
}
