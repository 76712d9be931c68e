#!/usr/bin/env bash
# DBSCAN and assignment, C++ (bench_mapper) against scikit-learn / scipy on the same generated inputs.
# usage: bench/mapper/run_side_by_side.sh [BUILD_DIR]   (default build-mapper; needs /usr/bin/python3 with
# numpy, sklearn, scipy). Inputs go to $SIO_BENCH_DIR (default /tmp/sio-mapper-bench), made once.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build-mapper}
baselines=${SIO_SHARED_DIR:-$root/../shared}/tools/baselines
export SIO_BENCH_DIR=${SIO_BENCH_DIR:-/tmp/sio-mapper-bench}
mkdir -p "$SIO_BENCH_DIR"
/usr/bin/python3 - "$baselines" "$SIO_BENCH_DIR" <<'PY'
import os, sys
sys.path.insert(0, sys.argv[1]); import gen_lanes as g
d = sys.argv[2]
for n in (10_000, 100_000, 1_000_000):
    p = f'{d}/lanes_{n}.f64'
    if not os.path.exists(p): g.gen_lanes(n).tofile(p)
for n in (1000, 3000):
    p = f'{d}/lap_{n}.f64'
    if not os.path.exists(p): g.gen_lap(n, 'sparse').tofile(p)
PY
"$build/bench/mapper/bench_mapper" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_format=json --benchmark_out="$SIO_BENCH_DIR/cpp.json" --benchmark_out_format=json >/dev/null
: >"$SIO_BENCH_DIR/py.jsonl"
for n in 10000 100000 1000000; do
  reps=5; [[ $n == 1000000 ]] && reps=3
  /usr/bin/python3 "$baselines/sklearn_dbscan.py" "$SIO_BENCH_DIR/lanes_$n.f64" 0.5 6 $reps >>"$SIO_BENCH_DIR/py.jsonl"
done
for n in 1000 3000; do
  /usr/bin/python3 "$baselines/scipy_lsa.py" "$SIO_BENCH_DIR/lap_$n.f64" $n $n maximize 3 >>"$SIO_BENCH_DIR/py.jsonl"
done
/usr/bin/python3 - "$SIO_BENCH_DIR" <<'PY'
import json, sys
d = sys.argv[1]
cpp = {b['run_name']: b for b in json.load(open(f'{d}/cpp.json'))['benchmarks'] if b.get('aggregate_name') == 'median'}
py = [json.loads(l) for l in open(f'{d}/py.jsonl')]
ms = lambda b: b['real_time'] * {'ms': 1, 'us': 1e-3, 'ns': 1e-6, 's': 1e3}[b['time_unit']]
print('| case | C++ 1 thread ms | C++ 2 threads ms | reference ms | ratio (2 threads) | C++ peak B/pt | ref peak RSS MB | clusters C++ / ref |')
print('| --- | --- | --- | --- | --- | --- | --- | --- |')
for r in (x for x in py if x['tool'] == 'sklearn.DBSCAN'):
    n = r['n']
    b1 = cpp[f'BM_Dbscan/n:{n}/threads:1/process_time/real_time']
    b2 = cpp[f'BM_Dbscan/n:{n}/threads:2/process_time/real_time']
    ref = r['median_s'] * 1e3
    print(f"| DBSCAN n={n} | {ms(b1):.2f} | {ms(b2):.2f} | {ref:.1f} (sklearn) | {ref / ms(b2):.0f}x | "
          f"{b2['peak_bytes_per_point']:.1f} | {r['peak_rss_kb'] / 1024:.0f} | {int(b2['clusters'])} / {r['n_clusters']} |")
for r in (x for x in py if x['tool'] == 'scipy.linear_sum_assignment'):
    n = r['rows']
    t = cpp[f'BM_Assignment/n:{n}/from_dense:0/real_time']
    dn = cpp[f'BM_Assignment/n:{n}/from_dense:1/real_time']
    ref = r['median_s'] * 1e3
    sp = r.get('sparse_median_s')
    print(f"| assignment {n}x{n} (triplets / dense input) | {ms(t):.2f} / {ms(dn):.2f} | - | {ref:.1f} (scipy dense)"
          f"{'' if sp is None else f', {sp * 1e3:.1f} (scipy sparse, full matching)'} | {ref / ms(t):.0f}x | - | - | "
          f"objective {t['objective']:.0f} / {r['objective']:.0f} |")
PY
