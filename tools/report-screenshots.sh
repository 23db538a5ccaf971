#!/usr/bin/env bash
# Screenshots of `stride report` pages in a real browser (Debian's chromium, headless), to
# check that a page renders offline: `apt-get install -y chromium` first (needs root).
#
#   tools/report-screenshots.sh OUT_DIR REPORT.html [REPORT.html ...]
#       OUT_DIR/<report folder name>.png: the whole page, 900 px wide, as tall as the page
#       (estimated from its figures and table rows; set HEIGHT to override)
#   FIGURE=<figure id> tools/report-screenshots.sh OUT_DIR REPORT.html [...]
#       OUT_DIR/<report folder name>-<figure id>.png: that figure with its caption, 860 px wide
#
# Why not a URL with #<figure id>: chromium's --screenshot paints the document from its top,
# while after a jump to an anchor only the tiles around the scrolled-to place are rastered, so
# the image comes out blank (white) at any window size, virtual-time budget or compositor flag.
# So the page is always taken from its top: whole, in a window as tall as the page, or, for
# one figure, from a page of its own holding that figure and the report's style sheet.
#
# Networking is off in the browser: a page that needed a resource from elsewhere would show
# it missing.
set -euo pipefail
out=${1:?usage: [FIGURE=id] $0 OUT_DIR REPORT.html...}
shift
[ $# -gt 0 ] || { echo "usage: [FIGURE=id] $0 OUT_DIR REPORT.html..." >&2; exit 2; }
command -v chromium >/dev/null || { echo "chromium not found: apt-get install -y chromium" >&2; exit 2; }
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# shoot FILE.html PNG WIDTH HEIGHT: the page from its top, networking off.
shoot() {
    rm -rf "$work/profile"
    chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
        --disable-background-networking --disable-component-update --disable-sync \
        --proxy-server=127.0.0.1:9 --user-data-dir="$work/profile" --hide-scrollbars \
        --screenshot="$2" --window-size="$3,$4" "file://$(realpath "$1")" >/dev/null 2>&1
    [ -s "$2" ] || { echo "chromium wrote no $2" >&2; exit 1; }
}

for page in "$@"; do
    name=$(basename "$(dirname "$(realpath "$page")")")
    if [ -n "${FIGURE:-}" ]; then
        one="$work/$name-$FIGURE.html"
        # The page's head (its style sheet), the one figure, and the end of the page.
        awk -v id="<figure id=\"$FIGURE\"" '
            /<body>/ { print; head = 1; next }
            !head { print; next }
            index($0, id) == 1 { fig = 1 }
            fig { print }
            fig && /<\/figure>/ { fig = 0; found = 1 }
            END { print "</body></html>"; if (!found) exit 1 }
        ' "$page" > "$one" || { echo "$page has no figure $FIGURE" >&2; exit 2; }
        png="$out/$name-$FIGURE.png"
        shoot "$one" "$png" 860 "${HEIGHT:-600}"
    else
        # About 600 px a figure with its caption, 32 px a table row, 900 px of headings.
        figures=$(grep -c '<figure id=' "$page" || true)
        rows=$(grep -o '<tr' "$page" | wc -l)
        png="$out/$name.png"
        shoot "$page" "$png" 900 "${HEIGHT:-$((900 + 600 * figures + 32 * rows))}"
    fi
    echo "$page → $png"
done
