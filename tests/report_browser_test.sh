#!/usr/bin/env bash
# `riderless report` opened in headless Chromium (issue 14): the page loads from the file
# alone (self-contained) and its screenshot shows the figures.
#
#   report_browser_test.sh BIN_DIR DOMAIN [KEEP_DIR]
#
# "Shows the figures" is measured against the same page with its pictures taken out: the
# figures are most of what a screenshot of the report holds, so the real page's screenshot
# (PNG, compressed, of the whole page) must be at least 1.5 times larger (measured December
# 2026: 2.3 times, 2.33 MB against 1.01 MB; of its top 6000 px only, as before, it had fallen to
# 1.51 as the report grew). A broken or missing picture (Chromium's small broken-image icon)
# fails that, and the browser's own count of decoded pictures must be all of them. Chromium runs in a network namespace of its own with
# nothing but loopback, so it cannot reach anything, and need not.
set -u
bin=$1
domain=$2
keep=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
command -v chromium >/dev/null || { echo "FAIL: chromium not installed (Debian package chromium; deploy/install-deps.sh)"; exit 1; }
if [ "$(id -u)" -ne 0 ]; then echo "skipped: needs root for a network namespace"; exit 0; fi

"$bin/riderless" report --out "$tmp/report" --domain "$domain" >"$tmp/out" 2>"$tmp/err"
rc=$?
[ "$rc" -eq 0 ] || { echo "FAIL: riderless report: exit $rc"; cat "$tmp/out" "$tmp/err"; exit 1; }
cat "$tmp/out"
page="$tmp/report/index.html"
# Self-contained: nothing but the page's own data: URIs.
if grep -Eo '(src|href)="[^"]*"' "$page" | grep -v '"data:image/png;base64,' | grep -q .; then
  echo "FAIL: the page refers to files or addresses:"; grep -Eo '(src|href)="[^"]*"' "$page" | grep -v data: | head; fail=1
fi
n=$(grep -o '<img ' "$page" | wc -l)
[ "$n" -ge 5 ] || { echo "FAIL: $n pictures in the page, expected 5"; fail=1; }
# The same page without its pictures, for the comparison.
sed -E 's/<img [^>]*>//g' "$page" >"$tmp/report/bare.html"

chrome() {  # chrome ARGS...: headless Chromium in a network namespace of its own
  unshare --net -- chromium --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --no-first-run --disable-background-networking --disable-component-update --disable-sync \
    --disable-default-apps --disable-extensions --user-data-dir="$tmp/profile" "$@"
}
# Every picture decoded, as the browser counts them, and the page's height: a copy of the page
# with a script that writes both into the DOM once it has loaded, dumped.
sed 's#</body>#<script>addEventListener("load",()=>{const im=[...document.images];document.body.setAttribute("data-decoded",im.filter(i=>i.complete\&\&i.naturalWidth>0).length+"/"+im.length);document.body.setAttribute("data-height",document.documentElement.scrollHeight)})</script></body>#' \
  "$page" >"$tmp/report/probe.html"
chrome --window-size=1500,6000 --dump-dom "file://$tmp/report/probe.html" >"$tmp/dom.html" 2>"$tmp/chromium.log"
decoded=$(grep -o 'data-decoded="[0-9]*/[0-9]*"' "$tmp/dom.html" | grep -o '[0-9]*/[0-9]*')
height=$(grep -o 'data-height="[0-9]*"' "$tmp/dom.html" | grep -o '[0-9]*')
echo "pictures decoded: ${decoded:-none} (of $n in the page); page height ${height:-unknown} px"
[ "$decoded" = "$n/$n" ] || { echo "FAIL: not every picture decodes in the browser"; fail=1; }
# The screenshots cover the whole page (capped at 20000 px), so that a picture at its end
# counts as much as one at its top.
window=$(( ${height:-6000} < 20000 ? ${height:-6000} : 20000 ))
shot() {  # shot PAGE PNG
  chrome --window-size=1500,"$window" --screenshot="$2" "file://$1" >"$tmp/chromium.log" 2>&1
  [ -s "$2" ] || { echo "FAIL: no screenshot of $1"; tail -n 20 "$tmp/chromium.log"; fail=1; }
}
shot "$page" "$tmp/report.png"
shot "$tmp/report/bare.html" "$tmp/bare.png"
if [ -s "$tmp/report.png" ] && [ -s "$tmp/bare.png" ]; then
  full=$(stat -c %s "$tmp/report.png")
  bare=$(stat -c %s "$tmp/bare.png")
  echo "screenshot: $full bytes with the figures, $bare bytes without"
  [ $((2 * full)) -ge $((3 * bare)) ] || { echo "FAIL: the screenshot does not show the figures ($full vs $bare bytes)"; fail=1; }
fi
if [ -n "$keep" ]; then mkdir -p "$keep" && cp -r "$tmp/report" "$tmp/report.png" "$tmp/bare.png" "$keep/"; fi
exit $fail
