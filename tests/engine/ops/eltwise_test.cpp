#include "engine/ops/eltwise.h"
#include "engine/reference/activation.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace engine;

namespace {
std::vector<float> run(ops::EltwiseOp op, ops::Activation act, const std::vector<float>& a, const std::vector<float>& b,
                       float alpha, float beta) {
    vk::Context& ctx = sio_test::context();
    const uint32_t n = static_cast<uint32_t>(a.size());
    vk::Arena arena(ctx);
    const vk::BufferSlice da = arena.allocate(ops::pad4(n) * 4), db = arena.allocate(ops::pad4(n) * 4),
                          dy = arena.allocate(ops::pad4(n) * 4);
    vk::upload(ctx, da, a.data(), n * 4);
    vk::upload(ctx, db, b.data(), n * 4);
    const ops::Eltwise e(ctx, op, act);
    vk::Recorder rec(ctx);
    rec.begin();
    e.record(rec, da, db, dy, n, alpha, beta);
    rec.run();
    std::vector<float> y(n);
    vk::download(ctx, dy, y.data(), n * 4);
    return y;
}
}  // namespace

TEST(Eltwise, OpsAndActivationsMatchReference) {
    std::mt19937 rng(3);
    std::normal_distribution<float> d(0.0f, 3.0f);
    for (uint32_t n : {1u, 255u, 256u, 257u, 4099u}) {
        std::vector<float> a(n), b(n);
        for (auto& v : a) v = d(rng);
        for (auto& v : b) v = d(rng);
        const auto add = run(ops::EltwiseOp::Add, ops::Activation::None, a, b, 0.5f, 2.0f);
        const auto mul = run(ops::EltwiseOp::Mul, ops::Activation::Relu, a, b, 1.0f, 1.0f);
        const auto gelu = run(ops::EltwiseOp::Unary, ops::Activation::Gelu, a, b, 1.0f, 1.0f);
        const auto sig = run(ops::EltwiseOp::Unary, ops::Activation::Sigmoid, a, b, 1.0f, 1.0f);
        for (uint32_t i = 0; i < n; ++i) {
            EXPECT_NEAR(add[i], 0.5f * a[i] + 2.0f * b[i], 1e-5f);
            EXPECT_NEAR(mul[i], std::max(0.0f, a[i] * b[i]), 1e-5f);
            // GELU's erf (a rational approximation) is good to 5e-7; allow 2e-6 absolute.
            EXPECT_NEAR(gelu[i], reference::activate(a[i], {reference::Activation::gelu}), 2e-6 * (1 + std::abs(a[i])));
            EXPECT_NEAR(sig[i], reference::activate(a[i], {reference::Activation::sigmoid}), 1e-6);
        }
    }
}
