#!/usr/bin/env bash
# `riderless report` opened in headless Chromium (issue 14): the page loads from the file
# alone (self-contained) and its screenshot shows the figures.
#
#   report_browser_test.sh BIN_DIR DOMAIN [KEEP_DIR]
#
# "Shows the figures" is measured against the same page with its pictures taken out: the
# figures are most of what a screenshot of the report holds, so the real page's screenshot
# (PNG, compressed) must be at least 1.5 times larger (measured: 2.1 times, 1.07 MB against
# 0.51 MB). A broken or missing picture (Chromium's
# small broken-image icon) fails that. Chromium runs in a network namespace of its own with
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

shot() {  # shot PAGE PNG
  unshare --net -- chromium --headless --no-sandbox --disable-gpu --hide-scrollbars \
    --no-first-run --disable-background-networking --disable-component-update --disable-sync \
    --disable-default-apps --disable-extensions --user-data-dir="$tmp/profile" \
    --window-size=1500,6000 --screenshot="$2" "file://$1" >"$tmp/chromium.log" 2>&1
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
