#!/usr/bin/env bash
# Fails when a source file includes a header its layer may not use (see docs/DESIGN.md, "Layering").
# Exit 0: clean; 1: a violation (listed); 2: the check itself could not run (a folder it checks is missing, or grep
# failed on a file), so a moved folder or an unreadable file never passes as "clean".
# tests/check_layering_test.sh proves it fails on a violating include.
set -u
root=${1:-.}
cd "$root" || { echo "layering: cannot enter $root"; exit 2; }
folders=(engine host tools shaders)
for d in "${folders[@]}"; do
  if [[ ! -d $d ]]; then echo "layering: $root/$d is missing: nothing to check there (moved?)"; exit 2; fi
done
fail=0
# grep_includes <pattern> <folder...>: every include line matching the pattern, as file:line:text. grep exits 1
# when nothing matches (fine) and 2 on an error (an unreadable file): that stops the check.
grep_includes() {
  local pattern=$1; shift
  local out rc
  out=$(grep -rnE "^\s*#\s*include\s*[<\"]($pattern)" "$@"); rc=$?
  if ((rc > 1)); then echo "layering: grep failed (exit $rc) searching $*" >&2; exit 2; fi
  printf '%s' "$out"
}
check() {  # check <pattern> <allowed-path-regex> <what>
  local all hits
  all=$(grep_includes "$1" "${folders[@]}") || exit 2
  hits=$(grep -vE "^($2)" <<<"$all")
  if [[ -n $hits ]]; then
    echo "layering: $3 included outside its layer:"; echo "$hits"; fail=1
  fi
}
check 'vulkan/' 'engine/vk/' 'Vulkan headers (only engine/vk)'
check 'GeographicLib/' 'host/geo/' 'GeographicLib (only host/geo)'
check 'osmium/' 'host/osm/' 'libosmium (only host/osm)'
check 'gdal|ogr_|cpl_' 'host/imagery/' 'GDAL (only host/imagery)'
check 'torch/' 'tools/train/' 'LibTorch (only tools/train)'
hits=$(grep_includes 'engine/' host) || exit 2
if [[ -n $hits ]]; then echo "layering: host/ includes engine/:"; echo "$hits"; fail=1; fi
if ((fail == 0)); then echo "layering: ok"; fi
exit $fail
