#!/usr/bin/env bash
# A picture of a workspace's run page 3D view (docs/gallery/report_view_demo.png): the page is
# opened in headless Chromium with a short script appended that puts the view at the top, colours
# it by photo or by class, and measures between the middles of the two outline sides farthest
# apart in x, 1.5 m up (as tests/cli/test_report_view.cpp does).
# Usage: bench/report_view_picture.sh WS OUT.png [photo|class]
set -euo pipefail
ws=$1 out=$2 colouring=${3:-photo}
[ -f "$ws/report.html" ] || { echo "report_view_picture: $ws/report.html: missing" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
read -r ax ay bx by < <(python3 - "$ws/metric/room.json" <<'PY'
import json, sys
o = json.load(open(sys.argv[1]))["outline"]
mid = [((o[i][0] + o[(i + 1) % 4][0]) / 2, (o[i][1] + o[(i + 1) % 4][1]) / 2) for i in range(4)]
f = 0 if abs(mid[0][0] - mid[2][0]) > abs(mid[1][0] - mid[3][0]) else 1
print(mid[f][0], mid[f][1], mid[f + 2][0], mid[f + 2][1])
PY
)
{
  cat "$ws/report.html"
  cat <<JS
<script>
window.addEventListener('load', function () {
  var view = document.getElementById('view3d');
  document.body.insertBefore(view, document.body.firstChild);
  var v = window.metricsfmView;
  if (!v) return;
  v.setColouring('$colouring' === 'class');
  v.click.apply(null, v.project($ax, $ay, 1.5));
  v.click.apply(null, v.project($bx, $by, 1.5));
});
</script>
JS
} > "$tmp/page.html"
timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run \
  --user-data-dir="$tmp/profile" --window-size=990,720 --hide-scrollbars --screenshot="$out" "file://$tmp/page.html" >/dev/null 2>&1
echo "report_view_picture: $out"
