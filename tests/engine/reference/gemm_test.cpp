// gemm, linear and activations against brute-force sums and known values.
#include "engine/reference/gemm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace engine::reference {
namespace {

using testing::max_abs_diff;
using testing::random_tensor;

TEST(Activation, KnownValues) {
    EXPECT_NEAR(activate(1.0, {Activation::gelu}), 0.8413447460685429, 1e-15);  // Phi(1)
    EXPECT_NEAR(activate(-1.0, {Activation::gelu}), -0.15865525393145707, 1e-15);
    EXPECT_NEAR(activate(1.0, {Activation::gelu_tanh}), 0.8411919906082768, 1e-15);
    EXPECT_NEAR(activate(0.0, {Activation::sigmoid}), 0.5, 0.0);
    EXPECT_NEAR(activate(2.0, {Activation::silu}), 2.0 / (1.0 + std::exp(-2.0)), 1e-15);
    EXPECT_EQ(activate(-3.0, {Activation::relu}), 0.0);
    EXPECT_NEAR(activate(-3.0, {Activation::leaky_relu, 0.2f}), -0.6, 1e-7);
    EXPECT_EQ(activate(-3.0, {Activation::none}), -3.0);
}

TEST(Activation, SigmoidSaturatesWithoutOverflow) {
    EXPECT_EQ(activate(1000.0, {Activation::sigmoid}), 1.0);
    EXPECT_EQ(activate(-1000.0, {Activation::sigmoid}), 0.0);
    EXPECT_FALSE(std::isnan(activate(-1000.0, {Activation::silu})));
}

TEST(Activation, GeluTanhIsCloseButNotEqualToExact) {
    double max_diff = 0.0;
    for (double x = -6.0; x <= 6.0; x += 0.01) {
        max_diff = std::max(max_diff, std::abs(activate(x, {Activation::gelu}) - activate(x, {Activation::gelu_tanh})));
    }
    EXPECT_GT(max_diff, 1e-4);
    EXPECT_LT(max_diff, 1e-3);
}

TEST(Activation, NamesRoundTrip) {
    for (const Activation a : {Activation::none, Activation::relu, Activation::leaky_relu, Activation::gelu,
                               Activation::gelu_tanh, Activation::silu, Activation::sigmoid}) {
        EXPECT_EQ(parse_activation(activation_name(a)), a);
    }
    EXPECT_THROW(parse_activation("swish"), Error);
}

TEST(Gemm, MatchesTripleLoopOnOddSizes) {
    std::mt19937 rng(1);
    for (const int64_t m : {1, 7, 65})
        for (const int64_t k : {1, 13, 63})
            for (const int64_t n : {1, 7, 65}) {
                const Tensor a = random_tensor({m, k}, rng), b = random_tensor({k, n}, rng),
                             bias = random_tensor({n}, rng);
                const Tensor c = gemm(a, b, &bias, {Activation::gelu});
                for (int64_t i = 0; i < m; ++i)
                    for (int64_t j = 0; j < n; ++j) {
                        double s = bias.data[j];
                        for (int64_t p = 0; p < k; ++p) s += static_cast<double>(a.data[i * k + p]) * b.data[p * n + j];
                        ASSERT_NEAR(c.data[i * n + j], activate(s, {Activation::gelu}), 1e-6)
                            << m << "x" << k << "x" << n;
                    }
            }
}

TEST(Gemm, RejectsMismatchedInnerDimension) {
    EXPECT_THROW(gemm(Tensor({2, 3}), Tensor({4, 5})), Error);
    const Tensor bad_bias({4});
    EXPECT_THROW(gemm(Tensor({2, 3}), Tensor({3, 5}), &bad_bias), Error);
}

TEST(Linear, EqualsGemmWithTransposedWeightAndKeepsLeadingDims) {
    std::mt19937 rng(2);
    const int64_t in = 13, out = 7;
    const Tensor x = random_tensor({2, 5, in}, rng), w = random_tensor({out, in}, rng), b = random_tensor({out}, rng);
    Tensor wt({in, out});
    for (int64_t o = 0; o < out; ++o)
        for (int64_t i = 0; i < in; ++i) wt.data[i * out + o] = w.data[o * in + i];
    const Tensor y = linear(x, w, &b, {Activation::relu});
    ASSERT_EQ(y.shape, (Shape{2, 5, out}));
    Tensor x2 = x;
    x2.shape = {10, in};
    Tensor expect = gemm(x2, wt, &b, {Activation::relu});
    expect.shape = y.shape;
    EXPECT_LE(max_abs_diff(y, expect), 1e-6);
    EXPECT_THROW(linear(Tensor({2, 12}), w), Error);
}

}  // namespace
}  // namespace engine::reference
