#!/bin/sh
# The report in headless Chromium (Debian's chromium): a copy of report.html with a probe script added at its end
# loads with no console error or uncaught exception, the inline map's defect labels do not overlap (their boxes
# from the DOM), and the 3D view's WebGL canvas draws non-blank pixels. A screenshot is written beside the
# test's output. Usage: browser_check.sh report.html OUT_DIR
set -eu
report=$1 out=$2
mkdir -p "$out"
probe="$out/report-probe.html"
# The probe: errors are collected from the start (a listener in the head), the checks run after load.
sed 's|<head>|<head><script>window.__errors=[];window.addEventListener("error",function(e){__errors.push(String(e.message))});var __ce=console.error;console.error=function(){__errors.push([].join.call(arguments," "));__ce.apply(console,arguments)};</script>|' "$report" > "$probe"
cat >> "$probe" <<'PROBE'
<script>
window.addEventListener('load', function () { setTimeout(function () {
  var r = {errors: window.__errors};
  var boxes = [];
  document.querySelectorAll('#map svg g.defect text').forEach(function (t) { var b = t.getBBox(); boxes.push([b.x, b.y, b.width, b.height]); });
  var overlaps = 0;
  for (var i = 0; i < boxes.length; i++) for (var j = i + 1; j < boxes.length; j++) {
    var a = boxes[i], b = boxes[j];
    if (a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]) overlaps++;
  }
  r.labels = boxes.length; r.overlaps = overlaps;
  var cv = document.getElementById('view3d');
  r.canvas = !!cv; r.drawn = 0;
  if (cv) {
    var c2 = document.createElement('canvas'); c2.width = cv.width; c2.height = cv.height;
    var g = c2.getContext('2d'); g.drawImage(cv, 0, 0);
    var d = g.getImageData(0, 0, c2.width, c2.height).data;
    for (var k = 0; k < d.length; k += 4) if (d[k] < 250 || d[k + 1] < 250 || d[k + 2] < 250) r.drawn++;
  }
  var pre = document.createElement('pre'); pre.id = 'probe-result'; pre.textContent = JSON.stringify(r);
  document.body.appendChild(pre);
}, 500); });
</script>
PROBE
flags="--headless --no-sandbox --disable-gpu-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader --hide-scrollbars"
chromium $flags --window-size=1280,2400 --virtual-time-budget=20000 --dump-dom "file://$(realpath "$probe")" > "$out/report-dom.html" 2> "$out/chromium.log" || true
chromium $flags --window-size=1280,2400 --virtual-time-budget=20000 --screenshot="$out/report.png" "file://$(realpath "$report")" >> "$out/chromium.log" 2>&1 || true
result=$(sed -n 's|.*<pre id="probe-result">\(.*\)</pre>.*|\1|p' "$out/report-dom.html" | sed 's/&quot;/"/g')
[ -n "$result" ] || { echo "browser_check: the probe did not run (see $out/chromium.log)"; exit 1; }
[ -s "$out/report.png" ] || { echo "browser_check: no screenshot"; exit 1; }
/usr/bin/python3 - "$result" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
bad = []
if r["errors"]: bad.append("console errors: %s" % r["errors"][:3])
if r["labels"] == 0: bad.append("no map labels found")
if r["overlaps"]: bad.append("%d overlapping label pairs" % r["overlaps"])
if r["canvas"] and r["drawn"] < 100: bad.append("the 3D canvas is blank (%d pixels drawn)" % r["drawn"])
if bad: print("browser_check: " + "; ".join(bad)); sys.exit(1)
print("report ok in chromium: %d labels, no overlap, %d canvas pixels drawn, no console error" % (r["labels"], r["drawn"]))
PY
