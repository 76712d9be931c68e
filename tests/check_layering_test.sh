#!/usr/bin/env bash
# The layering check cannot pass by accident: on a temporary tree it passes when clean, fails (exit 1, naming the
# file) on each kind of violating include, and fails (exit 2) when a folder it checks is missing or a file cannot
# be read.
set -u
check_sh=$1
tmp=$(mktemp -d)
trap 'chmod -R u+rwX "$tmp" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
expect() {  # expect <name> <want-rc> <want-substring> <tree>
  local name=$1 want_rc=$2 want=$3 tree=$4 out rc
  out=$(bash "$check_sh" "$tree" 2>&1); rc=$?
  if [[ $rc -ne $want_rc ]]; then echo "FAIL $name: exit $rc, want $want_rc"; echo "$out"; fail=1; return; fi
  if [[ -n $want && $out != *"$want"* ]]; then echo "FAIL $name: output lacks '$want'"; echo "$out"; fail=1; return; fi
  echo "ok   $name"
}
clean_tree() {  # clean_tree <dir>: one legal include of each kind
  mkdir -p "$1"/{engine/vk,engine/ops,host/geo,host/osm,host/imagery,host/mapper,tools/train,tools/pipeline,shaders}
  echo '#include <vulkan/vulkan.h>' > "$1/engine/vk/context.cpp"
  echo '#include "engine/vk/context.h"' > "$1/engine/ops/gemm.cpp"
  echo '#include <GeographicLib/LocalCartesian.hpp>' > "$1/host/geo/frame.cpp"
  echo '#include <osmium/io/any_input.hpp>' > "$1/host/osm/osm.cpp"
  echo '#include <gdal_priv.h>' > "$1/host/imagery/geotiff.cpp"
  echo '#include <torch/torch.h>' > "$1/tools/train/main.cpp"
  echo '#include "engine/session/session.h"' > "$1/tools/pipeline/lane_source.cpp"
  echo '#include "host/mapper/mapper.h"' > "$1/host/mapper/graph.cpp"
  echo '#version 450' > "$1/shaders/relu.comp"
}

clean_tree "$tmp/clean"
expect "clean tree passes" 0 "layering: ok" "$tmp/clean"

# One violation of each rule, each in its own copy of the clean tree.
violation() {  # violation <name> <file> <include line> <substring of the message>
  local t=$tmp/v$((++n))
  cp -r "$tmp/clean" "$t"
  mkdir -p "$(dirname "$t/$2")"
  printf '// a comment\n  #  include %s\n' "$3" > "$t/$2"
  expect "$1" 1 "$4" "$t"
  if ! bash "$check_sh" "$t" 2>&1 | grep -qF "$2"; then echo "FAIL $1: the message does not name $2"; fail=1; fi
}
n=0
violation "Vulkan outside engine/vk" host/mapper/bad.cpp '<vulkan/vulkan.h>' "Vulkan headers"
violation "Vulkan in engine/ops" engine/ops/bad.cpp '<vulkan/vulkan_core.h>' "Vulkan headers"
violation "GeographicLib outside host/geo" host/mapper/bad.cpp '<GeographicLib/Geodesic.hpp>' "GeographicLib"
violation "libosmium outside host/osm" tools/pipeline/bad.h '<osmium/osm.hpp>' "libosmium"
violation "GDAL outside host/imagery" host/mapper/bad.cpp '"gdal_priv.h"' "GDAL"
violation "LibTorch outside tools/train" tools/pipeline/bad.cpp '<torch/script.h>' "LibTorch"
violation "host includes engine" host/mapper/bad.cpp '"engine/vk/context.h"' "host/ includes engine/"

# A folder it checks is missing (moved or renamed): not a pass.
for d in engine host tools shaders; do
  t=$tmp/missing-$d
  cp -r "$tmp/clean" "$t"
  rm -rf "${t:?}/$d"
  expect "missing $d/ fails" 2 "$d is missing" "$t"
done
expect "a tree that does not exist fails" 2 "" "$tmp/no-such-tree"

# grep failing on a file (unreadable, an I/O error) is not a pass. A grep that reports such an error (exit 2) for
# every recursive search stands in for it, since root reads even a chmod 000 file.
mkdir -p "$tmp/bin"
{
  echo '#!/usr/bin/env bash'
  echo 'if [[ $1 == -rnE ]]; then echo "grep: host/mapper/graph.cpp: Input/output error" >&2; exit 2; fi'
  echo "exec $(command -v grep) \"\$@\""
} > "$tmp/bin/grep"
chmod +x "$tmp/bin/grep"
out=$(PATH=$tmp/bin:$PATH bash "$check_sh" "$tmp/clean" 2>&1); rc=$?
if [[ $rc -eq 2 && $out == *"grep failed"* ]]; then echo "ok   a grep error fails"; else echo "FAIL a grep error: exit $rc"; echo "$out"; fail=1; fi
if [[ $(id -u) -ne 0 ]]; then
  t=$tmp/unreadable
  cp -r "$tmp/clean" "$t"
  chmod 000 "$t/host/mapper/graph.cpp"
  expect "an unreadable file fails" 2 "grep failed" "$t"
fi
if ((fail == 0)); then echo "all layering self-test cases ok"; fi
exit $fail
