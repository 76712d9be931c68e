#include "engine/session/session.h"
#include "engine/ops/half.h"
#include "engine/reference/parallel.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <random>

using namespace engine;

namespace {

struct Tiles {
    std::vector<uint8_t> rgb;
    std::vector<float> coeffs;
    model::TileBatch batch(int64_t n, int64_t first = 0, int64_t size = 256) const {
        const size_t px = size_t(size) * size * 3;
        return {n, std::span<const uint8_t>(rgb.data() + first * px, n * px),
                std::span<const float>(coeffs.data() + first * 3, n * 3)};
    }
};

// Road-like tiles: a bright band with lane marks on dark asphalt, masked to zero outside the road.
Tiles make_tiles(int64_t n, int64_t size, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> noise(0, 40);
    std::uniform_real_distribution<float> c(-1.0f, 1.0f);
    Tiles t;
    t.rgb.resize(size_t(n) * size * size * 3);
    for (int64_t k = 0; k < n; ++k) {
        const int64_t y0 = size / 4 + k * 7 % (size / 4);
        for (int64_t y = 0; y < size; ++y)
            for (int64_t x = 0; x < size; ++x) {
                uint8_t* p = &t.rgb[((k * size + y) * size + x) * 3];
                const bool road = y >= y0 && y < y0 + size / 2;
                const bool mark = road && (y - y0) % (size / 8) == 0 && (x / 12) % 2 == 0;
                for (int ch = 0; ch < 3; ++ch)
                    p[ch] = road ? static_cast<uint8_t>(mark ? 230 - noise(rng) : 70 + noise(rng)) : 0;
            }
        for (int i = 0; i < 3; ++i) t.coeffs.push_back(c(rng));
    }
    return t;
}

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
    double m = 0.0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, double(std::abs(a[i] - b[i])));
    return m;
}

void compare(const model::Weights& w, uint32_t batch, uint32_t max_batch, double tol,
             const session::SessionOptions& base = {}) {
    vk::Context& ctx = sio_test::context();
    const Tiles tiles = make_tiles(batch, w.config.image_size, 7 + batch);
    model::ForwardOptions fo;
    fo.fold_batch_norm = true;
    const auto t0 = std::chrono::steady_clock::now();
    const reference::Tensor want = model::forward(w, tiles.batch(batch, 0, w.config.image_size), fo);
    const auto t1 = std::chrono::steady_clock::now();
    session::SessionOptions so = base;
    so.max_batch = max_batch;
    session::Session s(ctx, w, so);
    std::vector<float> got(s.output_floats(batch));
    s.run(tiles.batch(batch, 0, w.config.image_size), got);
    const auto t2 = std::chrono::steady_clock::now();
    ASSERT_EQ(got.size(), want.data.size());
    const double diff = max_abs_diff(got, want.data);
    EXPECT_LE(diff, tol) << w.config.name << " batch " << batch;
    std::printf(
        "[ info ] %s batch %u: max |vulkan - reference| = %.3g (reference %.1f s, session incl. setup %.1f s)\n",
        w.config.name.c_str(), batch, diff, std::chrono::duration<double>(t1 - t0).count(),
        std::chrono::duration<double>(t2 - t1).count());
}

}  // namespace

TEST(Session, LiteMatchesTheReferenceForwardAtBatch1) {
    const model::Weights w = model::random_weights(model::lite_config(), 11);
    compare(w, 1, 1, 1e-4);
}

TEST(Session, LiteMatchesTheReferenceForwardAtBatch8) {
    const model::Weights w = model::random_weights(model::lite_config(), 12);
    compare(w, 8, 8, 1e-4);
}

TEST(Session, HeadWidthsThatAreNotAMultipleOfFourArePadded) {
    // The paper preset's heads are 98 wide; this small config exercises the same padded-head path (22 -> 24).
    model::SioNetConfig c = model::lite_config();
    c.width = 132;
    c.heads = 6;
    c.mlp_hidden = 200;
    model::validate(c);
    const model::Weights w = model::random_weights(c, 13);
    compare(w, 2, 2, 1e-4);
}

// The fp16 storage path (GPU kernel family, run here on lavapipe): every GEMM weight stored as fp16. Without
// batch norm (nothing folded at load) the reference forward over the same weights rounded to fp16 is what the
// session computes, to the fp32 tolerance; the weights take about half the memory; the CPU family refuses it.
TEST(Session, HalfWeightsMatchTheReferenceOverRoundedWeights) {
    vk::Context& ctx = sio_test::context();
    if (!ctx.info().storage_16bit) GTEST_SKIP() << "no 16-bit storage buffers on this device";
    model::SioNetConfig c = model::lite_config();
    c.norm = model::NormKind::none;
    c.reducer_norm = model::NormKind::none;
    model::validate(c);
    model::Weights w = model::random_weights(c, 16);
    int rounded = 0;
    for (auto& [name, t] : w.tensors)
        if (t.shape.size() >= 2 && name.ends_with(".weight") && name != "transformer.road_embed.weight") {
            t.data = ops::round_to_half(t.data);
            ++rounded;
        }
    EXPECT_GE(rounded, 4 * int(c.depth) + 12) << "linear and conv weights";
    session::SessionOptions half;
    half.variant = ops::Variant::Gpu;
    half.half_weights = true;
    compare(w, 2, 2, 1e-4, half);

    session::SessionOptions full = half;
    full.half_weights = false;
    const session::Session s16(ctx, w, half), s32(ctx, w, full);
    EXPECT_LT(double(s16.weight_bytes()), 0.6 * double(s32.weight_bytes()));
    session::SessionOptions cpu = half;
    cpu.variant = ops::Variant::Cpu;
    EXPECT_THROW(session::Session(ctx, w, cpu), session::Error);
}

TEST(Session, RejectsBadBatches) {
    vk::Context& ctx = sio_test::context();
    const model::Weights w = model::random_weights(model::lite_config(), 14);
    session::SessionOptions so;
    so.max_batch = 2;
    session::Session s(ctx, w, so);
    const Tiles tiles = make_tiles(3, 256, 1);
    std::vector<float> out(s.output_floats(3));
    EXPECT_THROW(s.run(tiles.batch(3), out), session::Error);
    EXPECT_THROW(s.collect(out), session::Error);
    std::vector<float> small(10);
    s.submit(tiles.batch(1));
    EXPECT_THROW(s.collect(small), session::Error);
}

// ~575 GFLOP per tile: minutes on the CPU reference, so run on demand:
//   session_test --gtest_also_run_disabled_tests --gtest_filter='*Paper*'
TEST(Session, DISABLED_PaperMatchesTheReferenceForwardAtBatch1) {
    reference::set_reference_threads(2);
    const model::Weights w = model::random_weights(model::paper_config(), 15);
    compare(w, 1, 1, 1e-4);
}
