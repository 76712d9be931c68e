#include "engine/ops/gemm.h"
#include "engine/ops/half.h"
#include "engine/reference/gemm.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace engine;
namespace ref = engine::reference;

namespace {

struct Case {
    uint32_t M, N, K;
};

// Writes a rows x cols matrix into a zero-padded buffer with a pitch of pad4(cols) floats.
std::vector<float> padded(const ref::Tensor& t, uint32_t rows_padded) {
    const uint32_t rows = static_cast<uint32_t>(t.dim(0)), cols = static_cast<uint32_t>(t.dim(1));
    const uint32_t ld = ops::pad4(cols);
    std::vector<float> out(size_t(std::max(rows, rows_padded)) * ld, 0.0f);
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t c = 0; c < cols; ++c) out[size_t(r) * ld + c] = t.data[size_t(r) * cols + c];
    return out;
}

ref::Tensor random_tensor(ref::Shape shape, std::mt19937& rng) {
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    ref::Tensor t(std::move(shape));
    for (float& v : t.data) v = d(rng);
    return t;
}

// Max |gpu - ref| relative to the largest reference magnitude: fp32 accumulation over K terms against a double
// reference stays below ~K * 2^-24 in the worst case; we allow 4e-6 * sqrt(K) + 1e-6 (declared tolerance).
double rel_error(const std::vector<float>& got, uint32_t ldc, const ref::Tensor& want) {
    const uint32_t rows = static_cast<uint32_t>(want.dim(0)), cols = static_cast<uint32_t>(want.dim(1));
    double max_diff = 0.0, max_ref = 1e-30;
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t c = 0; c < cols; ++c) {
            const double w = want.data[size_t(r) * cols + c];
            max_diff = std::max(max_diff, std::abs(double(got[size_t(r) * ldc + c]) - w));
            max_ref = std::max(max_ref, std::abs(w));
        }
    return max_diff / max_ref;
}

// Records one GEMM of shape c over the uploaded operands, runs it and returns C (pitch pad4(N)).
std::vector<float> run_gemm(const ops::Gemm& gemm, const Case& c, const vk::BufferSlice& da, const vk::BufferSlice& db,
                            const vk::BufferSlice& dbias, const vk::BufferSlice& dc) {
    vk::Context& ctx = sio_test::context();
    vk::Recorder rec(ctx);
    rec.begin();
    ops::GemmArgs args;
    args.M = c.M, args.N = c.N, args.K = c.K;
    gemm.record(rec, da, db, dbias, dc, args);
    rec.run();
    std::vector<float> got(size_t(c.M) * ops::pad4(c.N));
    vk::download(ctx, dc, got.data(), got.size() * 4);
    return got;
}

void run_case(const Case& c, ops::Variant variant, ops::Activation act, ref::Activation ref_act, uint32_t seed) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(seed);
    const ref::Tensor a = random_tensor({c.M, c.K}, rng), b = random_tensor({c.K, c.N}, rng),
                      bias = random_tensor({c.N}, rng);
    const ref::Tensor want = ref::gemm(a, b, &bias, {ref_act});

    vk::Arena arena(ctx);
    const std::vector<float> ha = padded(a, c.M), hb = padded(b, ops::pad4(c.K));
    std::vector<float> hbias(ops::pad4(c.N), 0.0f);
    std::copy(bias.data.begin(), bias.data.end(), hbias.begin());
    const vk::BufferSlice da = arena.allocate(ha.size() * 4), db = arena.allocate(hb.size() * 4),
                          dbias = arena.allocate(hbias.size() * 4),
                          dc = arena.allocate(size_t(c.M) * ops::pad4(c.N) * 4);
    vk::upload(ctx, da, ha.data(), ha.size() * 4);
    vk::upload(ctx, db, hb.data(), hb.size() * 4);
    vk::upload(ctx, dbias, hbias.data(), hbias.size() * 4);

    const ops::Gemm gemm(ctx, act, true, variant);
    const std::vector<float> got = run_gemm(gemm, c, da, db, dbias, dc);
    const double tol = 4e-6 * std::sqrt(double(c.K)) + 1e-6;
    EXPECT_LE(rel_error(got, ops::pad4(c.N), want), tol)
        << ops::variant_name(variant) << " M=" << c.M << " N=" << c.N << " K=" << c.K;
}

const Case kOddCases[] = {
    {1, 1, 1},
    {7, 7, 7},
    {63, 65, 64},
    {64, 64, 64},
    {65, 63, 65},
    {1, 1000, 7},
    {1000, 1, 13},
    {129, 257, 3},
    {17, 130, 1000},
    // column tails of the CPU variant: 64 and 33 past a multiple of 128 (two dispatches)
    {33, 192, 20},
    {40, 161, 9},
    // workgroups of 2, 1 and 8 subgroups ({129, 257, 3}: 4; the CPU variant narrows them for small M x N)
    {100, 40, 9},
    {128, 128, 37},
    {300, 512, 16}};

}  // namespace

class GemmVariants : public ::testing::TestWithParam<ops::Variant> {};

TEST_P(GemmVariants, MatchesReferenceOnOddShapes) {
    uint32_t seed = 1;
    for (const Case& c : kOddCases) run_case(c, GetParam(), ops::Activation::None, ref::Activation::none, seed++);
}

TEST_P(GemmVariants, FusesActivations) {
    run_case({65, 67, 33}, GetParam(), ops::Activation::Relu, ref::Activation::relu, 11);
    run_case({65, 67, 33}, GetParam(), ops::Activation::Gelu, ref::Activation::gelu, 12);
    run_case({65, 67, 33}, GetParam(), ops::Activation::Sigmoid, ref::Activation::sigmoid, 13);
}

TEST_P(GemmVariants, MatchesReferenceAtTheTransformerShape) {
    // 4096 tokens x 784 width, as one image's tokens at the paper preset.
    run_case({4096, 784, 784}, GetParam(), ops::Activation::None, ref::Activation::none, 99);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, GemmVariants, ::testing::Values(ops::Variant::Cpu, ops::Variant::Gpu),
                         [](const auto& info) { return std::string(ops::variant_name(info.param)); });

TEST(Gemm, BatchedWithSharedWeights) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(5);
    const uint32_t M = 19, N = 24, K = 12, batch = 3;
    const ref::Tensor b = random_tensor({K, N}, rng);
    std::vector<ref::Tensor> as;
    std::vector<float> ha;
    for (uint32_t i = 0; i < batch; ++i) {
        as.push_back(random_tensor({M, K}, rng));
        const auto p = padded(as.back(), M);
        ha.insert(ha.end(), p.begin(), p.end());
    }
    vk::Arena arena(ctx);
    const auto hb = padded(b, K);
    const vk::BufferSlice da = arena.allocate(ha.size() * 4), db = arena.allocate(hb.size() * 4),
                          dc = arena.allocate(size_t(batch) * M * N * 4);
    vk::upload(ctx, da, ha.data(), ha.size() * 4);
    vk::upload(ctx, db, hb.data(), hb.size() * 4);
    const ops::Gemm gemm(ctx, ops::Activation::None, false);
    ops::GemmArgs g;
    g.M = M, g.N = N, g.K = K, g.batch = batch, g.stride_a = M * K, g.stride_b = 0, g.stride_c = M * N;
    vk::Recorder rec(ctx);
    rec.begin();
    gemm.record(rec, da, db, {}, dc, g);
    rec.run();
    std::vector<float> got(size_t(batch) * M * N);
    vk::download(ctx, dc, got.data(), got.size() * 4);
    for (uint32_t i = 0; i < batch; ++i) {
        const ref::Tensor want = ref::gemm(as[i], b);
        const std::vector<float> part(got.begin() + i * M * N, got.begin() + (i + 1) * M * N);
        EXPECT_LE(rel_error(part, N, want), 1e-5) << "batch entry " << i;
    }
}

// The fp16 storage path (GPU variant, run here on lavapipe): the weight operand, A or B, stored as fp16. Against
// the reference over the same operand rounded to fp16 it is exact up to fp32 accumulation (the tolerance of the
// fp32 cases); against the unrounded operand it is off by fp16 rounding, which the test also sees (so the fp16
// buffer is what was read). The CPU variant refuses it.
TEST(Gemm, HalfWeightsOnTheGpuVariant) {
    vk::Context& ctx = sio_test::context();
    if (!ctx.info().storage_16bit) GTEST_SKIP() << "no 16-bit storage buffers on this device";
    for (const ops::HalfOperand half : {ops::HalfOperand::A, ops::HalfOperand::B}) {
        std::mt19937 rng(half == ops::HalfOperand::A ? 21 : 22);
        const Case c{70, 45, 130};
        ref::Tensor a = random_tensor({c.M, c.K}, rng), b = random_tensor({c.K, c.N}, rng);
        const ref::Tensor bias = random_tensor({c.N}, rng);
        const ref::Tensor want_full = ref::gemm(a, b, &bias, {ref::Activation::relu});
        ref::Tensor& w = half == ops::HalfOperand::A ? a : b;
        w.data = ops::round_to_half(w.data);
        const ref::Tensor want = ref::gemm(a, b, &bias, {ref::Activation::relu});

        vk::Arena arena(ctx);
        const std::vector<float> ha = padded(a, c.M), hb = padded(b, ops::pad4(c.K));
        std::vector<float> hbias(ops::pad4(c.N), 0.0f);
        std::copy(bias.data.begin(), bias.data.end(), hbias.begin());
        const std::vector<uint16_t> hw = ops::to_half(half == ops::HalfOperand::A ? ha : hb);
        const vk::BufferSlice da = arena.allocate(half == ops::HalfOperand::A ? hw.size() * 2 : ha.size() * 4),
                              db = arena.allocate(half == ops::HalfOperand::B ? hw.size() * 2 : hb.size() * 4),
                              dbias = arena.allocate(hbias.size() * 4),
                              dc = arena.allocate(size_t(c.M) * ops::pad4(c.N) * 4);
        if (half == ops::HalfOperand::A) {
            vk::upload(ctx, da, hw.data(), hw.size() * 2);
            vk::upload(ctx, db, hb.data(), hb.size() * 4);
        } else {
            vk::upload(ctx, da, ha.data(), ha.size() * 4);
            vk::upload(ctx, db, hw.data(), hw.size() * 2);
        }
        vk::upload(ctx, dbias, hbias.data(), hbias.size() * 4);
        ops::GemmOptions o{ops::Activation::Relu, true, false, false, ops::GemmOut::RowMajor};
        o.half = half;
        const ops::Gemm gemm(ctx, o, ops::Variant::Gpu);
        const std::vector<float> got = run_gemm(gemm, c, da, db, dbias, dc);
        const char* which = half == ops::HalfOperand::A ? "A" : "B";
        EXPECT_LE(rel_error(got, ops::pad4(c.N), want), 4e-6 * std::sqrt(double(c.K)) + 1e-6) << which;
        EXPECT_GT(rel_error(got, ops::pad4(c.N), want_full), 1e-5) << which << ": the fp32 operand was read";

        EXPECT_THROW(ops::Gemm(ctx, o, ops::Variant::Cpu), vk::Error);
    }
}

TEST(Gemm, RejectsUndersizedBuffers) {
    vk::Context& ctx = sio_test::context();
    vk::Arena arena(ctx);
    const vk::BufferSlice small = arena.allocate(64);
    const ops::Gemm gemm(ctx);
    vk::Recorder rec(ctx);
    rec.begin();
    ops::GemmArgs g;
    g.M = 64, g.N = 64, g.K = 64;
    EXPECT_THROW(gemm.record(rec, small, small, small, small, g), vk::Error);
    rec.end();
}
