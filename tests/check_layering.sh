#!/usr/bin/env bash
# Fails when a source file includes a header its layer may not use (see docs/DESIGN.md, "Layering").
set -u
root=${1:-.}
cd "$root" || exit 2
fail=0
check() {  # check <pattern> <allowed-path-regex> <what>
  local hits
  hits=$(grep -rnE "^\s*#\s*include\s*[<\"]($1)" engine host tools shaders 2>/dev/null | grep -vE "^($2)" || true)
  if [[ -n $hits ]]; then
    echo "layering: $3 included outside its layer:"; echo "$hits"; fail=1
  fi
}
check 'vulkan/' 'engine/vk/' 'Vulkan headers (only engine/vk)'
check 'GeographicLib/' 'host/geo/' 'GeographicLib (only host/geo)'
check 'osmium/' 'host/osm/' 'libosmium (only host/osm)'
check 'gdal|ogr_|cpl_' 'host/imagery/' 'GDAL (only host/imagery)'
check 'torch/' 'tools/train/' 'LibTorch (only tools/train)'
hits=$(grep -rnE '^\s*#\s*include\s*"engine/' host 2>/dev/null || true)
if [[ -n $hits ]]; then echo "layering: host/ includes engine/:"; echo "$hits"; fail=1; fi
if ((fail == 0)); then echo "layering: ok"; fi
exit $fail
