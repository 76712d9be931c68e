#!/usr/bin/env bash
# Mesa A/B (issue "The engine against the CPU peer", item 2): the same binary on the system's lavapipe (Debian 12:
# Mesa 22.3) and on bookworm-backports' (Mesa 25.0), alternated, a machine-speed probe before each pair.
#   bash bench/engine/mesa_ab.sh BUILD OUT [ROUNDS]        (as root: apt-get update/download of the backports suite)
# The backports driver is unpacked under OUT/mesa (dpkg -x) and chosen per process with VK_ICD_FILENAMES; nothing
# is installed over the system's Mesa. Writes OUT/{probe,m22,m25}_<round>.txt and OUT/mesa_ab.md (medians).
set -euo pipefail
build=$1 out=$2 rounds=${3:-6}
mkdir -p "$out/apt/lists/partial" "$out/debs" "$out/mesa"
out=$(cd "$out" && pwd)
echo "deb http://deb.debian.org/debian bookworm-backports main" >"$out/apt/backports.list"
apt=(-o Dir::Etc::sourcelist="$out/apt/backports.list" -o Dir::Etc::sourceparts=- -o Dir::State::Lists="$out/apt/lists")
lib=$out/mesa/usr/lib/x86_64-linux-gnu
if [[ ! -f $lib/libvulkan_lvp.so ]]; then
  apt-get "${apt[@]}" update >/dev/null
  # libdrm: Mesa 25 needs >= 2.4.121 (bookworm has 2.4.114); LLVM stays the system's libllvm15.
  (cd "$out/debs" && apt-get "${apt[@]}" download mesa-vulkan-drivers/bookworm-backports \
    libdrm2/bookworm-backports libdrm-amdgpu1/bookworm-backports)
  for d in "$out"/debs/*.deb; do dpkg -x "$d" "$out/mesa"; done
fi
sed "s#\"library_path\": \"[^\"]*\"#\"library_path\": \"$lib/libvulkan_lvp.so\"#" \
  "$out/mesa/usr/share/vulkan/icd.d/lvp_icd.json" >"$out/lvp25.json"
net=$build/bench/engine/bench_network
for r in $(seq 1 "$rounds"); do
  "$build/bench/engine/bench_gemm" --benchmark_filter='Gemm/cpu/1024' --benchmark_min_time=1 2>/dev/null |
    grep -o 'GFLOP/s=[0-9.]*' >"$out/probe_$r.txt"
  "$net" --preset lite --batches 8 --reps 5 >"$out/m22_$r.txt" 2>&1
  VK_ICD_FILENAMES=$out/lvp25.json LD_LIBRARY_PATH=$lib "$net" --preset lite --batches 8 --reps 5 >"$out/m25_$r.txt" 2>&1
done
/usr/bin/python3 - "$out" "$rounds" <<'PY'
import re, statistics as st, sys
out, rounds = sys.argv[1], int(sys.argv[2])
def read(f):
    d, total = {}, None
    for line in open(f):
        m = re.match(r'\| 8 \| [\d.]+ \| ([\d.]+) \| ([\d.]+) \|', line)
        if m and total is None: total = (float(m.group(1)), float(m.group(2)))
        m = re.match(r'\| ([a-z][a-z_0-9]*) \| ([\d.]+) \| ([\d.-]+) \|', line)
        if m and m.group(1) not in d: d[m.group(1)] = float(m.group(2))
    return total, d
runs = {v: [read(f'{out}/{v}_{r}.txt') for r in range(1, rounds + 1)] for v in ('m22', 'm25')}
probe = [float(open(f'{out}/probe_{r}.txt').read().split('=')[1]) for r in range(1, rounds + 1)]
with open(f'{out}/mesa_ab.md', 'w') as f:
    f.write(f'probe GFLOP/s per round: {", ".join(f"{p:.1f}" for p in probe)}\n\n')
    f.write('| | Mesa 22.3 | Mesa 25.0 | 25 / 22 |\n| --- | --- | --- | --- |\n')
    for i, name in ((0, 'tiles/s (batch 8)'), (1, 'GFLOP/s')):
        a, b = (st.median(t[i] for t, _ in runs[v]) for v in ('m22', 'm25'))
        f.write(f'| {name} | {a:.1f} | {b:.1f} | {b / a:.2f} |\n')
    for k in runs['m22'][0][1]:
        a, b = (st.median(d[k] for _, d in runs[v]) for v in ('m22', 'm25'))
        f.write(f'| {k} device ms | {a:.2f} | {b:.2f} | {b / a:.2f} |\n')
print(open(f'{out}/mesa_ab.md').read())
PY
