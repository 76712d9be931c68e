#!/bin/bash
# Where a lavapipe kernel spends its time, in the JIT code llvmpipe made of it (docs/design/engine-network.md,
# "What llvmpipe 22.3 makes of our shaders"). Needs perf, gdb and objdump (binutils); Linux only.
#
#   tools/jit-profile.sh OUT BENCHMARK [FILTER]
#   tools/jit-profile.sh /tmp/fc1 build/bench/engine/bench_layers 'Linear/2072/128/512/2/0'
#
# Runs the benchmark (Google Benchmark filter FILTER) for a while, samples it with perf, dumps the anonymous
# executable mappings (the JIT code) with gdb while it runs, disassembles them, and prints the samples per JIT
# function and per loop (backward jumps over 2000 bytes) with the instruction mix of the hottest loop.
# Leaves OUT.s (disassembly), OUT.ips (samples per address) and OUT.perf.
set -euo pipefail
OUT=${1:?usage: jit-profile.sh OUT BENCHMARK [FILTER]}
BIN=${2:?usage: jit-profile.sh OUT BENCHMARK [FILTER]}
FILTER=${3:-.}
for t in perf gdb objdump /usr/bin/python3; do
    command -v "$t" > /dev/null || { echo "jit-profile.sh: $t not found" >&2; exit 2; }
done
"$BIN" --benchmark_filter="$FILTER" --benchmark_min_time=12 > /dev/null 2>&1 &
P=$!
trap 'kill $P 2> /dev/null || true' EXIT
sleep 3  # past pipeline creation and the first runs
perf record -F 4999 -p "$P" -o "$OUT.perf" -- sleep 4 > /dev/null 2>&1
: > "$OUT.s"
grep "r-xp 00000000 00:00 0" "/proc/$P/maps" | while read -r range _; do
    a=${range%-*} b=${range#*-}
    gdb -p "$P" -batch -ex "dump binary memory $OUT.bin 0x$a 0x$b" > /dev/null 2>&1
    objdump -D -b binary -mi386:x86-64 --adjust-vma="0x$a" "$OUT.bin" >> "$OUT.s"
done
rm -f "$OUT.bin"
perf script -i "$OUT.perf" -F ip 2> /dev/null | sort | uniq -c > "$OUT.ips"
/usr/bin/python3 - "$OUT" <<'PY'
import collections, re, sys
out = sys.argv[1]
samples = {}
for line in open(out + '.ips'):
    c, ip = line.split()
    samples[int(ip, 16)] = int(c)
total = sum(samples.values())
ins = []
for line in open(out + '.s'):
    m = re.match(r'\s*([0-9a-f]+):\t[^\t]*\t(\S+)\s*(.*)', line)
    if m:
        ins.append((int(m.group(1), 16), m.group(2), m.group(3)))
def count(lo, hi):
    return sum(v for ip, v in samples.items() if lo <= ip <= hi)
print(f"{total} samples, {count(ins[0][0], ins[-1][0]) if ins else 0} in JIT code")
funcs, start = [], ins[0][0] if ins else 0
for a, op, _ in ins:
    if op == 'ret':
        funcs.append((start, a))
        start = a + 1
hottest = None
for lo, hi in funcs:
    c = count(lo, hi)
    if c < 0.02 * total:
        continue
    print(f"function {lo:x}-{hi:x}: {hi - lo} bytes, {100 * c / total:.1f} % of samples")
    for a, op, arg in ins:
        m = re.match(r'0x([0-9a-f]+)', arg)
        if lo <= a <= hi and op.startswith('j') and m and int(m.group(1), 16) < a - 2000:
            d = int(m.group(1), 16)
            lc = count(d, a)
            print(f"  loop {d:x}-{a:x}: {a - d} bytes, {100 * lc / total:.1f} % of samples")
            if hottest is None or lc > hottest[2]:
                hottest = (d, a, lc)
if hottest:
    n, s = collections.Counter(), collections.Counter()
    for a, op, _ in ins:
        if hottest[0] <= a <= hottest[1]:
            n[op] += 1
            s[op] += samples.get(a, 0)
    print(f"hottest loop: {sum(n.values())} instructions; mnemonic, count, samples")
    for op, k in n.most_common(15):
        print(f"  {op:12s} {k:6d} {s[op]:7d}")
PY
