#include "engine/ops/gemm.h"
#include "engine/ops/half.h"
#include "engine/reference/gemm.h"
#include "op_harness.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// fp32 accumulation over K terms against a double reference stays below ~K * 2^-24 of the largest magnitude in
// the worst case; we allow 4e-6 * sqrt(K) + 1e-6 of the largest reference magnitude (declared tolerance).
double tolerance(uint32_t K, const ref::Tensor& want) {
    return (4e-6 * std::sqrt(double(K)) + 1e-6) * sio_test::max_abs(want.data);
}

// One GEMM of shape c over a, b (pitches pad4 of their widths) and bias: C = want, pitch pad4(N). C's padding
// columns are not compared: the epilogue writes act(0) there (0.5 after a sigmoid).
sio_test::OpCase gemm_case(const ops::Gemm& gemm, const Case& c, sio_test::Bytes a, sio_test::Bytes b,
                           const ref::Tensor& bias, const ref::Tensor& want, double tol, std::string name) {
    std::vector<float> hbias(ops::pad4(c.N), 0.0f);
    std::copy(bias.data.begin(), bias.data.end(), hbias.begin());
    sio_test::OpCase oc{std::move(name),
                        {std::move(a), std::move(b), sio_test::floats(hbias)},
                        sio_test::zeros(size_t(c.M) * ops::pad4(c.N)),
                        padded(want, c.M),
                        tol};
    oc.bounds.assign(oc.expected.size(), 1e30);
    for (uint32_t m = 0; m < c.M; ++m) std::fill_n(oc.bounds.begin() + std::ptrdiff_t(m) * ops::pad4(c.N), c.N, tol);
    oc.record = [&gemm, c](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        ops::GemmArgs args;
        args.M = c.M, args.N = c.N, args.K = c.K;
        gemm.record(rec, in[0], in[1], in[2], out, args);
    };
    return oc;
}

std::string shape_name(ops::Variant variant, const Case& c) {
    return std::string(ops::variant_name(variant)) + " M=" + std::to_string(c.M) + " N=" + std::to_string(c.N) +
           " K=" + std::to_string(c.K);
}

void run_case(const Case& c, ops::Variant variant, ops::Activation act, ref::Activation ref_act, uint32_t seed) {
    std::mt19937 rng(seed);
    const ref::Tensor a = random_tensor({c.M, c.K}, rng), b = random_tensor({c.K, c.N}, rng),
                      bias = random_tensor({c.N}, rng);
    const ref::Tensor want = ref::gemm(a, b, &bias, {ref_act});
    const ops::Gemm gemm(sio_test::context(), act, true, variant);
    EXPECT_TRUE(sio_test::run_case(gemm_case(gemm, c, sio_test::floats(padded(a, c.M)),
                                             sio_test::floats(padded(b, ops::pad4(c.K))), bias, want,
                                             tolerance(c.K, want), shape_name(variant, c))));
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
    std::mt19937 rng(5);
    const uint32_t M = 19, N = 24, K = 12, batch = 3;
    const ref::Tensor b = random_tensor({K, N}, rng);
    std::vector<float> ha, want;
    for (uint32_t i = 0; i < batch; ++i) {
        const ref::Tensor a = random_tensor({M, K}, rng);
        const auto p = padded(a, M);
        ha.insert(ha.end(), p.begin(), p.end());
        const ref::Tensor w = ref::gemm(a, b);
        want.insert(want.end(), w.data.begin(), w.data.end());
    }
    const ops::Gemm gemm(sio_test::context(), ops::Activation::None, false);
    sio_test::OpCase c{"batched",
                       {sio_test::floats(ha), sio_test::floats(padded(b, K))},
                       sio_test::zeros(want.size()),
                       want,
                       1e-5 * sio_test::max_abs(want)};
    c.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        ops::GemmArgs g;
        g.M = M, g.N = N, g.K = K, g.batch = batch, g.stride_a = M * K, g.stride_b = 0, g.stride_c = M * N;
        gemm.record(rec, in[0], in[1], {}, out, g);
    };
    EXPECT_TRUE(sio_test::run_case(c));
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

        const std::vector<float> ha = padded(a, c.M), hb = padded(b, ops::pad4(c.K));
        const std::vector<uint16_t> hw = ops::to_half(half == ops::HalfOperand::A ? ha : hb);
        const sio_test::Bytes da = half == ops::HalfOperand::A ? sio_test::halves(hw) : sio_test::floats(ha),
                              db = half == ops::HalfOperand::B ? sio_test::halves(hw) : sio_test::floats(hb);
        ops::GemmOptions o{ops::Activation::Relu, true, false, false, ops::GemmOut::RowMajor};
        o.half = half;
        const ops::Gemm gemm(ctx, o, ops::Variant::Gpu);
        const std::string which = half == ops::HalfOperand::A ? "A" : "B";
        EXPECT_TRUE(sio_test::run_case(gemm_case(gemm, c, da, db, bias, want, tolerance(c.K, want), which)));
        EXPECT_FALSE(
            sio_test::run_case(gemm_case(gemm, c, da, db, bias, want_full, 1e-5 * sio_test::max_abs(want_full.data),
                                         which + " against the fp32 operand")))
            << which << ": the fp32 operand was read";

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
