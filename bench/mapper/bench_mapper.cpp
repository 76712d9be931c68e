// DBSCAN and assignment on the inputs of ../shared/tools/baselines/gen_lanes.py, read from $SIO_BENCH_DIR
// (lanes_<N>.f64, lap_<n>.f64; run_side_by_side.sh writes them). Peak heap bytes per point are counted by
// replacing the global operator new of this program.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <new>
#include <string>
#include <vector>

#include "host/mapper/assignment.h"
#include "host/mapper/dbscan.h"

namespace {

std::atomic<size_t> g_live{0}, g_peak{0};

void note_alloc(size_t bytes) {
    const size_t now = g_live.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    size_t peak = g_peak.load(std::memory_order_relaxed);
    while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {}
}

}  // namespace

// Each block carries its size in a 16-byte header so that delete can subtract it.
void* operator new(size_t bytes) {
    void* p = std::malloc(bytes + 16);
    if (!p) throw std::bad_alloc();
    *static_cast<size_t*>(p) = bytes;
    note_alloc(bytes);
    return static_cast<char*>(p) + 16;
}
void operator delete(void* p) noexcept {
    if (!p) return;
    char* base = static_cast<char*>(p) - 16;
    g_live.fetch_sub(*reinterpret_cast<size_t*>(base), std::memory_order_relaxed);
    std::free(base);
}
void operator delete(void* p, size_t) noexcept { operator delete(p); }
// The mapper's scratch buffers are aligned allocations (2 MiB for the large ones): count them too.
void* operator new(size_t bytes, std::align_val_t align) {
    const size_t a = std::max(static_cast<size_t>(align), size_t{16});
    void* p = std::aligned_alloc(a, (bytes + a + a - 1) / a * a);
    if (!p) throw std::bad_alloc();
    *static_cast<size_t*>(p) = bytes;
    note_alloc(bytes);
    return static_cast<char*>(p) + a;
}
void operator delete(void* p, std::align_val_t align) noexcept {
    if (!p) return;
    const size_t a = std::max(static_cast<size_t>(align), size_t{16});
    char* base = static_cast<char*>(p) - a;
    g_live.fetch_sub(*reinterpret_cast<size_t*>(base), std::memory_order_relaxed);
    std::free(base);
}
void operator delete(void* p, size_t, std::align_val_t align) noexcept { operator delete(p, align); }

namespace {

std::string bench_dir() {
    const char* d = std::getenv("SIO_BENCH_DIR");
    return d ? d : "/tmp/sio-mapper-bench";
}

std::vector<double> read_f64(const std::string& path, size_t count) {
    std::vector<double> v(count);
    std::ifstream f(path, std::ios::binary);
    f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(count * sizeof(double)));
    if (!f) v.clear();
    return v;
}

void BM_Dbscan(benchmark::State& state) {
    const size_t n = static_cast<size_t>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    const std::string path = bench_dir() + "/lanes_" + std::to_string(n) + ".f64";
    const std::vector<double> xy = read_f64(path, 2 * n);
    if (xy.empty()) {
        state.SkipWithError(("missing " + path + " (run bench/mapper/run_side_by_side.sh)").c_str());
        return;
    }
    const size_t before = g_live.load();
    g_peak.store(before);
    int32_t clusters = host::mapper::dbscan(xy.data(), n, 0.5, 6, threads).n_clusters;
    const size_t peak = g_peak.load() - before;  // the result's 5 bytes per point included
    for (auto _ : state) {
        host::mapper::DbscanResult r = host::mapper::dbscan(xy.data(), n, 0.5, 6, threads);
        benchmark::DoNotOptimize(r.labels.data());
        clusters = r.n_clusters;
    }
    state.counters["clusters"] = clusters;
    state.counters["peak_bytes_per_point"] = static_cast<double>(peak) / static_cast<double>(n);
    state.counters["points_per_s"] =
        benchmark::Counter(static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Dbscan)
    ->ArgsProduct({{10000, 100000, 1000000}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();

// gen_lanes.py's sparse-like LAP: integer weights in [1, 1000], 95% zeros, maximised.
void BM_Assignment(benchmark::State& state) {
    const int32_t n = static_cast<int32_t>(state.range(0));
    const bool from_dense = state.range(1) != 0;
    const std::string path = bench_dir() + "/lap_" + std::to_string(n) + ".f64";
    const std::vector<double> w = read_f64(path, static_cast<size_t>(n) * static_cast<size_t>(n));
    if (w.empty()) {
        state.SkipWithError(("missing " + path + " (run bench/mapper/run_side_by_side.sh)").c_str());
        return;
    }
    std::vector<host::mapper::WeightedPair> triplets;
    for (int32_t r = 0; r < n; ++r)
        for (int32_t c = 0; c < n; ++c)
            if (const double x = w[static_cast<size_t>(r) * static_cast<size_t>(n) + static_cast<size_t>(c)]; x != 0.0)
                triplets.push_back({r, c, x});
    const Eigen::MatrixXd dense = Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(w.data(), n, n);
    double objective = 0.0;
    for (auto _ : state) {
        const host::mapper::AssignmentResult r = from_dense ? host::mapper::max_weight_assignment(dense)
                                                            : host::mapper::max_weight_assignment(n, n, triplets);
        objective = r.total_weight;
    }
    state.counters["objective"] = objective;
    state.counters["nonzeros"] = static_cast<double>(triplets.size());
}
BENCHMARK(BM_Assignment)
    ->ArgsProduct({{1000, 3000}, {0, 1}})
    ->ArgNames({"n", "from_dense"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
