// Per-op benchmarks at SIO-Net shapes: 3x3 convolutions (each path), linear layers, fused attention.
// GFLOP/s from device timestamps after a warm-up. Run: build/bench/engine/bench_layers
#include "engine/ops/conv2d.h"
#include "engine/ops/gemm.h"
#include "engine/ops/attention.h"

#include <benchmark/benchmark.h>

#include <random>

using namespace engine;

namespace {

vk::Context& ctx() {
    static vk::Context c(vk::ContextOptions::from_env());
    return c;
}

vk::BufferSlice random_slice(vk::Arena& arena, size_t floats, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    std::vector<float> v(floats);
    for (auto& x : v) x = d(rng);
    const auto s = arena.allocate(floats * 4);
    vk::upload(ctx(), s, v.data(), floats * 4);
    return s;
}

void report(benchmark::State& state, vk::Recorder& rec, double flops) {
    rec.end();
    rec.submit();
    rec.wait();
    double total_ms = 0.0;
    for (auto _ : state) {
        rec.submit();
        rec.wait();
        const double ms = rec.device_ms();
        total_ms += ms;
        state.SetIterationTime(ms * 1e-3);
    }
    state.counters["GFLOP/s"] = flops * state.iterations() / (total_ms * 1e-3) * 1e-9;
}

// args: tiles, in channels, out channels, size, stride, pixel shuffle, layouts (0 NCHW -> NCHW, 1 NCHW -> NHWC,
// 2 NHWC -> NHWC, 3 NHWC -> NCHW), path
void BM_Conv3x3(benchmark::State& state) {
    const auto tiles = uint32_t(state.range(0)), ic = uint32_t(state.range(1)), oc = uint32_t(state.range(2)),
               res = uint32_t(state.range(3)), stride = uint32_t(state.range(4));
    const bool ps = state.range(5) != 0, nhwc = state.range(6) == 1 || state.range(6) == 2,
               in_nhwc = state.range(6) >= 2;
    const auto path = static_cast<ops::ConvPath>(state.range(7));
    ops::ConvSpec s;
    if (in_nhwc)
        s.in = {ops::FeatureLayout::Nhwc, ic, res, res, 0, res * res * ops::pad4(ic), ops::pad4(ic)};
    else
        s.in = {ops::FeatureLayout::Nchw, ic, res, res, 0, ic * res * res, res * res};
    s.geometry = {3, stride, 1};
    s.out_channels = oc;
    s.pixel_shuffle = ps;
    s.act = ops::Activation::Relu;
    s.path = path;
    const uint32_t ores = (ps ? 2 : 1) * ((res + 2 - 3) / stride + 1), occ = ps ? oc / 4 : oc;
    if (nhwc)
        s.out = {ops::FeatureLayout::Nhwc, occ, ores, ores, 0, ores * ores * ops::pad4(occ), ops::pad4(occ)};
    else
        s.out = {ops::FeatureLayout::Nchw, occ, ores, ores, 0, occ * ops::pad4(ores * ores), ops::pad4(ores * ores)};
    const ops::Conv2d conv(ctx(), s);
    vk::Arena arena(ctx());
    const auto x = random_slice(arena, size_t(tiles) * ic * res * res, 1);
    const auto w = random_slice(arena, conv.pack_weights(std::vector<float>(size_t(oc) * ic * 9)).size(), 2);
    const auto b = random_slice(arena, ops::pad4(oc), 3);
    const auto scratch = arena.allocate(conv.scratch_bytes(tiles));
    const auto y = arena.allocate(size_t(tiles) * s.out.tile_stride * 4);
    vk::Recorder rec(ctx(), true);
    rec.begin();
    conv.record(rec, x, w, b, scratch, y, tiles, "conv");
    const ops::ConvPath got = conv.path();
    state.SetLabel(got == ops::ConvPath::Direct     ? "direct"
                   : got == ops::ConvPath::Implicit ? "implicit GEMM"
                                                    : "im2col + GEMM");
    report(state, rec, conv.flops(tiles));
}

// args: rows, in, out, activation (0 none, 2 GELU: ops::Activation), residual (1: C += the output buffer's
// previous contents, in place, as the transformer's out_proj and fc2 do)
void BM_Linear(benchmark::State& state) {
    const auto M = uint32_t(state.range(0)), K = uint32_t(state.range(1)), N = uint32_t(state.range(2));
    const auto act = static_cast<ops::Activation>(state.range(3));
    const bool residual = state.range(4) != 0;
    vk::Arena arena(ctx());
    const auto a = random_slice(arena, size_t(M) * ops::pad4(K), 1),
               bw = random_slice(arena, size_t(ops::pad4(K)) * ops::pad4(N), 2),
               bias = random_slice(arena, ops::pad4(N), 3), c = random_slice(arena, size_t(M) * ops::pad4(N), 4);
    const ops::Gemm g(ctx(), ops::GemmOptions{act, true, false, residual, ops::GemmOut::RowMajor});
    vk::Recorder rec(ctx(), true);
    rec.begin();
    ops::GemmArgs args;
    args.M = M, args.N = N, args.K = K;
    g.record(rec, a, bw, bias, c, args, "linear", residual ? c : vk::BufferSlice{});
    report(state, rec, ops::Gemm::flops(args));
}

// args: tiles, tokens, width, heads
void BM_Attention(benchmark::State& state) {
    const auto tiles = uint32_t(state.range(0)), T = uint32_t(state.range(1)), d = uint32_t(state.range(2)),
               heads = uint32_t(state.range(3));
    vk::Arena arena(ctx());
    const auto qkv = random_slice(arena, size_t(tiles) * T * 3 * d, 1);
    const auto out = arena.allocate(size_t(tiles) * T * d * 4);
    const ops::Attention attn(ctx(), d / heads);
    vk::Recorder rec(ctx(), true);
    rec.begin();
    attn.record(rec, qkv, out, T, d, heads, tiles);
    report(state, rec, ops::Attention::flops(T, d, tiles));
}

}  // namespace

// SIO-Net lite shapes at batch 8 (tiles, ic, oc, size, stride, pixel shuffle, layouts as above, path: 0 auto =
// direct where it applies, else implicit GEMM where it applies, 1 im2col + GEMM, 2 implicit GEMM).
BENCHMARK(BM_Conv3x3)
    ->Args({8, 3, 16, 256, 2, 0, 0, 0})    // cnn_enc.0
    ->Args({8, 3, 16, 256, 2, 0, 0, 1})    //   the same through im2col
    ->Args({8, 16, 16, 128, 2, 0, 0, 0})   // cnn_enc.1
    ->Args({8, 16, 16, 128, 2, 0, 0, 1})   //   the same through im2col
    ->Args({8, 16, 32, 64, 2, 0, 0, 0})    // cnn_enc.2
    ->Args({8, 16, 32, 64, 2, 0, 0, 1})    //   the same through im2col
    ->Args({8, 32, 12, 128, 1, 1, 0, 0})   // decoder.5 (conv to 4 x 3, shuffle to 256)
    ->Args({8, 32, 12, 128, 1, 1, 0, 2})   //   the same as an implicit GEMM
    ->Args({8, 32, 64, 64, 1, 1, 0, 0})    // decoder.4
    ->Args({8, 32, 64, 64, 1, 1, 0, 2})    //   the same as an implicit GEMM
    ->Args({8, 64, 64, 32, 1, 1, 0, 0})    // decoder.3
    ->Args({8, 64, 64, 32, 1, 1, 0, 2})    //   the same as an implicit GEMM
    ->Args({8, 128, 128, 16, 1, 1, 0, 0})  // decoder.2 (NCHW out at 32)
    ->Args({8, 128, 128, 16, 1, 1, 0, 2})  //   the same as an implicit GEMM
    ->Args({8, 256, 256, 8, 1, 1, 3, 0})   // decoder.1 (NHWC 8 x 8 in, NCHW out at 16): implicit GEMM over NHWC
    ->Args({8, 256, 256, 8, 1, 1, 3, 1})   //   the same through im2col
    ->Args({8, 128, 128, 16, 2, 0, 2, 0})  // reducer.convs.0 (the token grid, NHWC 16 -> 8)
    ->Args({8, 128, 128, 16, 2, 0, 2, 1})  //   the same through im2col
    ->Args({8, 128, 128, 8, 2, 0, 3, 0})   // cnn_enc.5 / reducer.convs.1 (NHWC 8 -> NCHW 4, pixel rows)
    ->Args({8, 128, 128, 8, 2, 0, 3, 1})   //   the same through im2col
    ->Args({8, 64, 64, 64, 1, 0, 0, 0})    // a plain 64 -> 64 at 64x64
    ->Args({8, 64, 64, 64, 1, 0, 0, 2})    //   the same as an implicit GEMM
    ->Args({8, 32, 32, 128, 1, 0, 0, 0})   // the notes' reference shape: 32 -> 32 at 128x128
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Linear)
    ->Args({8 * 259, 128, 512, 2, 0})  // lite mlp.fc1 (+ GELU), batch 8
    ->Args({8 * 259, 128, 512, 0, 0})  //   the same without the GELU
    ->Args({8 * 259, 512, 128, 0, 1})  // lite mlp.fc2 (+ residual)
    ->Args({8 * 259, 128, 384, 0, 0})  // lite attn.in_proj
    ->Args({8 * 259, 128, 128, 0, 1})  // lite attn.out_proj (+ residual)
    ->Args({8 * 259, 128, 128, 0, 0})  //   the same without the residual
    ->Args({4099, 784, 3136, 2, 0})    // paper mlp.fc1 (+ GELU), batch 1
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Attention)
    ->Args({8, 259, 128, 4})   // lite, batch 8
    ->Args({1, 4099, 800, 8})  // paper, batch 1 (heads padded 98 -> 100)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    benchmark::AddCustomContext("vulkan_device", ctx().info().name);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
