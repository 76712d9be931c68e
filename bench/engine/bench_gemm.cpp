// GEMM and dispatch-overhead benchmarks on the device the runtime picks (SIO_VK_DEVICE to choose).
// GFLOP/s counters come from device timestamps of the dispatch (after a warm-up run); wall time includes the
// submit and fence wait. Run: build/bench/engine/bench_gemm --benchmark_min_time=1
#include "engine/ops/eltwise.h"
#include "engine/ops/gemm.h"

#include <benchmark/benchmark.h>

#include <chrono>

#include <memory>
#include <random>

using namespace engine;

namespace {

vk::Context& ctx() {
    static vk::Context c(vk::ContextOptions::from_env());
    return c;
}

void fill_random(const vk::BufferSlice& s, size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    std::vector<float> v(n);
    for (auto& x : v) x = d(rng);
    vk::upload(ctx(), s, v.data(), n * 4);
}

void BM_Gemm(benchmark::State& state, ops::Variant variant) {
    const auto M = static_cast<uint32_t>(state.range(0)), N = static_cast<uint32_t>(state.range(1)),
               K = static_cast<uint32_t>(state.range(2));
    vk::Arena arena(ctx());
    const size_t na = size_t(M) * ops::pad4(K), nb = size_t(ops::pad4(K)) * ops::pad4(N), nc = size_t(M) * ops::pad4(N);
    const auto a = arena.allocate(na * 4), b = arena.allocate(nb * 4), bias = arena.allocate(ops::pad4(N) * 4),
               c = arena.allocate(nc * 4);
    fill_random(a, na, 1);
    fill_random(b, nb, 2);
    fill_random(bias, ops::pad4(N), 3);
    const ops::Gemm gemm(ctx(), ops::Activation::None, true, variant);
    vk::Recorder rec(ctx(), true);
    rec.begin();
    ops::GemmArgs g;
    g.M = M, g.N = N, g.K = K;
    gemm.record(rec, a, b, bias, c, g, "gemm");
    rec.end();
    rec.submit();
    rec.wait();  // warm-up
    double device_ms = 0.0;
    for (auto _ : state) {
        rec.submit();
        rec.wait();
        const double ms = rec.device_ms();
        device_ms += ms;
        state.SetIterationTime(ms > 0 ? ms * 1e-3 : 1e-9);
    }
    const double flops = ops::Gemm::flops(g);
    state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9 * state.iterations() / (device_ms * 1e-3));
    state.counters["device_ms"] = device_ms / state.iterations();
    state.SetLabel(std::string(ops::variant_name(gemm.variant())) + " on " + ctx().info().name);
}

// 100 small dependent dispatches (each waits for the previous one's writes) in one command buffer and one
// submit: the per-dispatch cost of the runtime on this device, wall time including submit + fence.
void BM_DependentDispatches(benchmark::State& state) {
    const int count = static_cast<int>(state.range(0));
    vk::Arena arena(ctx());
    const auto y = arena.allocate(256 * 4), one = arena.allocate(256 * 4);
    fill_random(y, 256, 4);
    fill_random(one, 256, 5);
    const ops::Eltwise add(ctx(), ops::EltwiseOp::Add);
    vk::Recorder rec(ctx());
    rec.begin();
    for (int i = 0; i < count; ++i) add.record(rec, y, one, y, 256);
    rec.end();
    rec.submit();
    rec.wait();
    double total_us = 0.0;
    for (auto _ : state) {
        const auto t0 = std::chrono::steady_clock::now();
        rec.submit();
        rec.wait();
        const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
        total_us += us;
        state.SetIterationTime(us * 1e-6);
    }
    state.counters["us_per_dispatch"] = total_us / (static_cast<double>(state.iterations()) * count);
    state.SetLabel(ctx().info().name);
}

void register_all() {
    for (auto v : {ops::Variant::Cpu, ops::Variant::Gpu}) {
        const std::string name = std::string("Gemm/") + ops::variant_name(v);
        benchmark::RegisterBenchmark(name.c_str(), BM_Gemm, v)
            ->Args({1024, 1024, 1024})
            ->Args({4096, 784, 784})
            ->Args({4096, 768, 784})
            ->Args({4096, 3136, 784})  // paper MLP up-projection, one tile
            ->Args({2176, 512, 128})   // lite MLP, batch 8 x 272 tokens
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    }
    benchmark::RegisterBenchmark("DependentDispatches", BM_DependentDispatches)
        ->Arg(100)
        ->UseManualTime()
        ->Unit(benchmark::kMicrosecond);
}

}  // namespace

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("vulkan_device", ctx().info().name);
    benchmark::AddCustomContext("device_class", vk::device_class_name(ctx().info().device_class));
    register_all();
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
