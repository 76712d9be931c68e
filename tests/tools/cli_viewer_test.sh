#!/usr/bin/env bash
# The run folder's map viewer (tools/pipeline/viewer.h) in a real browser: the demo's DIR/index.html opened from
# file:// in headless Chromium (tests/tools/viewer_check.py, DevTools protocol): no console error, the features on
# the canvas per layer equal the run's files, a toggle and a popup work, a screenshot is taken. The checker is
# shown to fail on a page with a script error, a missing file and a feature left out; an oracle run without
# imagery has no base layer and says so. Exits 77 without Chromium (tools/setup-debian.sh installs it).
# Usage: cli_viewer_test.sh <sio-mapper> [shared dir]
bin=$1
shared=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
source "$here/cli_lib.sh"
checker=(/usr/bin/python3 "$here/viewer_check.py")
if ! command -v chromium-headless-shell >/dev/null && ! command -v chromium >/dev/null; then
  echo "skipped: no chromium-headless-shell (tools/setup-debian.sh installs it)"; exit 77
fi

"$bin" demo --oracle --out "$tmp/demo" >"$tmp/demo.log" 2>&1 || { echo "FAIL demo"; cat "$tmp/demo.log"; exit 1; }
run=$tmp/demo/run
check "demo wrote the viewer" test -s "$run/index.html" -a -s "$run/viewer/data.js" -a -s "$run/viewer/leaflet.js"
check "the viewer has a base layer of imagery tiles" test -n "$(find "$run/viewer/tiles" -name '*.jpg' | head -1)"
check "no temporaries left" test -z "$(find "$run" -name '*.tmp.*')"

"${checker[@]}" check "$run" --truth "$tmp/demo/world/map.geojson" --screenshot "$tmp/shot.png"; rc=$?
[[ $rc -eq 77 ]] && exit 77
check "the demo's viewer: no console error, layers as the files, toggle, popup" test $rc -eq 0
check "the screenshot is a PNG" test "$(head -c 8 "$tmp/shot.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a

# The checker fails where the page is broken: a script error, a file that does not load, a feature not drawn.
broken() {  # broken <name> <command on the copy $tmp/b...>: the checker must exit 1
  local name=$1; shift
  rm -rf "$tmp/b"; cp -r "$run" "$tmp/b"
  "$@"
  "${checker[@]}" check "$tmp/b" --truth "$tmp/demo/world/map.geojson" >"$tmp/b.log" 2>&1
  check "the checker fails on $name" test $? -eq 1 || cat "$tmp/b.log"
}
broken "a script error" eval 'echo "window.SIO_VIEWER_DATA.no_such.field = 1;" >>"$tmp/b/viewer/data.js"'
broken "missing tiles" eval 'find "$tmp/b/viewer/tiles" -name "*.jpg" -delete'
broken "a missing picture" rm "$tmp/b/am_curve.png"
broken "a line not drawn" eval 'echo "window.SIO_VIEWER_DATA.layers.lines.pop();" >>"$tmp/b/viewer/data.js"'

# An oracle run without imagery: the page says there is no base layer, and still draws everything.
"$bin" run --oracle --osm "$tmp/demo/world/roads.osm" --ground-truth "$tmp/demo/world/map.geojson" \
  --out "$tmp/noimg" >"$tmp/noimg.log" 2>&1 || { echo "FAIL oracle run without imagery"; cat "$tmp/noimg.log"; fail=1; }
check "without imagery: no tiles, the page says so" \
  test ! -e "$tmp/noimg/viewer/tiles" -a -n "$(grep -F 'no base layer' "$tmp/noimg/viewer/data.js")"
"${checker[@]}" check "$tmp/noimg" --truth "$tmp/demo/world/map.geojson"
check "the viewer without imagery" test $? -eq 0

# A real aerial chip (SpaceNet Las Vegas, the shipped model, a bbox as in cli_inputs_test.sh), where ../shared has it.
dir=$shared/data/imagery/spacenet-vegas
if [[ -n $shared && -f $dir/RGB-PanSharpen_AOI_2_Vegas_img0.tif ]]; then
  "$bin" run --osm "$dir/AOI_2_Vegas_img0_ground_truth_randomized.geojson" --imagery "$dir/RGB-PanSharpen_AOI_2_Vegas_img0.tif" \
    --bbox=-115.1699,36.2379,-115.1677,36.2397 --out "$tmp/vegas" >"$tmp/vegas.log" 2>&1 && "${checker[@]}" check "$tmp/vegas"
  check "a real aerial chip's viewer" test $? -eq 0 || cat "$tmp/vegas.log"
else
  echo "note: ../shared/data/imagery/spacenet-vegas absent: the real chip's viewer is not checked"
fi
exit $fail
