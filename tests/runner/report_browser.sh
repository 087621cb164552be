# report_browser.sh: a headless browser (Debian's chromium) loads the
# index.html of a job report as a user would open it: no console or script
# error, no resource that fails to load, every image loaded (naturalWidth
# > 0), and a screenshot written.  The check runs a copy of index.html in
# the same folder with two small scripts added (errors collected from the
# start, images inspected at the load event; the verdict goes into the DOM,
# read back with --dump-dom).  Two negative controls prove the check can
# fail: with one PNG removed it must report that image broken, and with a
# console.error added it must report the error.
# Exit 77 (ctest: skipped) when no chromium is installed.
source "$(dirname "$0")/lib.sh" "$1" "$2" runner_report_browser
source "$(dirname "$0")/report_lib.sh"
CHROME=
for c in chromium chromium-browser google-chrome; do
  if command -v $c >/dev/null; then CHROME=$c; break; fi
done
if [ -z "$CHROME" ]; then
  say "runner_report_browser: skipped: no chromium installed (Debian: apt-get install chromium)"
  exit 77
fi
mkdir -p home profile
export HOME=$PWD/home
browser() { # ARGS...: headless chromium, its noise to chrome.log
  timeout 120 "$CHROME" --headless --no-sandbox --disable-gpu --no-first-run \
    --user-data-dir="$PWD/profile" --hide-scrollbars "$@" 2>>chrome.log
}

# One tiny job with snapshots (job 2 of the report sweep: D = 3).
"$G" enqueue --db b.db --set D=3 "${TINY[@]}" --set "snapshot_s=1, 5, 9" >/dev/null 2>&1
"$G" work --db b.db --until-empty 2>work.log
"$G" report --db b.db --job 1 --out rep >/dev/null 2>report.log
check_eq "report written" "$?" 0
nimg=$(grep -c '<img ' rep/index.html)
check "index.html shows images" test "$nimg" -ge 10

# check.html = index.html + the probes (probe-head.js first in <head>,
# probe-tail.js last in <body>); EXTRA is more HTML for the head.
cat >rep/probe-head.js <<'EOF'
var gpErrs = [];
window.addEventListener("error", function (e) {
  var t = e.target;
  if (t && t !== window) gpErrs.push("failed to load " + (t.src || t.href));
  else gpErrs.push("script error " + e.message);
}, true);
var gpConsoleError = console.error;
console.error = function () {
  gpErrs.push("console.error " + Array.prototype.join.call(arguments, " "));
  gpConsoleError.apply(console, arguments);
};
EOF
cat >rep/probe-tail.js <<'EOF'
window.addEventListener("load", function () {
  var bad = [], im = document.images;
  for (var i = 0; i < im.length; i++)
    if (!im[i].complete || im[i].naturalWidth === 0) bad.push(im[i].getAttribute("src"));
  var p = document.createElement("pre");
  p.id = "gp-verdict";
  p.textContent = "VERDICT" + " images=" + im.length + " broken=" + bad.length +
    " errors=" + gpErrs.length + " [" + bad.join(" ") + "] [" + gpErrs.join(" | ") + "]";
  document.body.appendChild(p);
});
EOF
make_check() { # OUT [EXTRA_HEAD_HTML]
  local extra=${2:-}
  sed -e "0,/<head>/s||<head><script src=\"probe-head.js\"></script>${extra//\//\\/}|" \
    -e 's|</body>|<script src="probe-tail.js"></script></body>|' rep/index.html >"rep/$1"
}
verdict() { # PAGE: the verdict line of the page, loaded headless
  browser --virtual-time-budget=10000 --dump-dom "file://$PWD/rep/$1" | grep -o 'VERDICT [^<]*'
}

make_check check.html
v=$(verdict check.html)
say "     $v"
check_match "the page loaded and the probe ran" <(echo "$v") "^VERDICT images=$nimg "
check_match "every image loaded (naturalWidth > 0)" <(echo "$v") " broken=0 "
check_match "no console error, script error or failed load" <(echo "$v") " errors=0 "

browser --window-size=1400,2400 --screenshot="$PWD/screenshot.png" "file://$PWD/rep/index.html" >/dev/null
check "screenshot written (1400 x 2400 PNG)" png_ok screenshot.png 1400 2400

# negative controls: the check must be able to fail
mv rep/fig3b.png fig3b.png.away
v=$(verdict check.html)
say "     (fig3b.png removed) $v"
check_match "with fig3b.png removed, the check reports it broken" <(echo "$v") \
  " broken=1 .*\[fig3b.png\]"
check_match "... and its failed load as an error" <(echo "$v") "failed to load file://.*fig3b.png"
mv fig3b.png.away rep/fig3b.png
make_check check-console.html '<script>console.error("probe test");</script>'
v=$(verdict check-console.html)
say "     (console.error added) $v"
check_match "with a console.error added, the check reports it" <(echo "$v") " errors=1 .*probe test"
finish
