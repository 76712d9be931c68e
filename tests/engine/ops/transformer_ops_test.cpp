#include "engine/ops/transformer_ops.h"
#include "engine/reference/attention.h"
#include "engine/reference/norm.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace engine;
namespace ref = engine::reference;

namespace {
ref::Tensor random_tensor(ref::Shape shape, std::mt19937& rng, float scale = 1.0f) {
    std::normal_distribution<float> d(0.0f, scale);
    ref::Tensor t(std::move(shape));
    for (float& v : t.data) v = d(rng);
    return t;
}

struct Dev {
    vk::Arena arena{sio_test::context()};
    vk::BufferSlice put(const std::vector<float>& v) {
        const auto s = arena.allocate(std::max<size_t>(v.size(), 4) * 4);
        vk::upload(sio_test::context(), s, v.data(), v.size() * 4);
        return s;
    }
    std::vector<float> get(const vk::BufferSlice& s, size_t n) {
        std::vector<float> v(n);
        vk::download(sio_test::context(), s, v.data(), n * 4);
        return v;
    }
};

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
    double m = 0.0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, double(std::abs(a[i] - b[i])));
    return m;
}
}  // namespace

TEST(LayerNorm, MatchesReference) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(1);
    for (auto [rows, d] : {std::pair{1u, 4u}, {7u, 128u}, {259u, 132u}, {65u, 784u}}) {
        const ref::Tensor x = random_tensor({rows, d}, rng, 3.0f), g = random_tensor({d}, rng),
                          b = random_tensor({d}, rng);
        // A large common offset: the two-pass variance must not cancel.
        ref::Tensor xo = x;
        for (auto& v : xo.data) v += 100.0f;
        const ref::Tensor want = ref::layer_norm(xo, g, b, 1e-5);
        Dev dev;
        const auto dx = dev.put(xo.data), dg = dev.put(g.data), db = dev.put(b.data),
                   dy = dev.put(std::vector<float>(xo.numel()));
        const ops::LayerNorm ln(ctx, 1e-5f);
        vk::Recorder rec(ctx);
        rec.begin();
        ln.record(rec, dx, dg, db, dy, rows, d);
        rec.run();
        EXPECT_LE(max_abs_diff(dev.get(dy, want.data.size()), want.data), 2e-4) << rows << "x" << d;
    }
}

class AttentionVariants : public ::testing::TestWithParam<ops::Variant> {};

TEST_P(AttentionVariants, MatchesReferenceWithoutTheScoreMatrix) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(2);
    struct Case {
        uint32_t tiles, tokens, width, heads;
    };
    for (const Case c :
         {Case{1, 1, 8, 2}, Case{2, 7, 32, 1}, Case{2, 259, 128, 4}, Case{1, 65, 96, 3}, Case{3, 17, 24, 2}}) {
        const ref::Tensor q = random_tensor({c.tiles, c.tokens, c.width}, rng),
                          k = random_tensor({c.tiles, c.tokens, c.width}, rng),
                          v = random_tensor({c.tiles, c.tokens, c.width}, rng);
        const ref::Tensor want = ref::scaled_dot_product_attention(q, k, v, c.heads);
        std::vector<float> qkv(size_t(c.tiles) * c.tokens * 3 * c.width);
        for (size_t r = 0; r < size_t(c.tiles) * c.tokens; ++r)
            for (uint32_t i = 0; i < c.width; ++i) {
                qkv[r * 3 * c.width + i] = q.data[r * c.width + i];
                qkv[r * 3 * c.width + c.width + i] = k.data[r * c.width + i];
                qkv[r * 3 * c.width + 2 * c.width + i] = v.data[r * c.width + i];
            }
        Dev dev;
        const auto dqkv = dev.put(qkv), dout = dev.put(std::vector<float>(want.numel()));
        const ops::Attention attn(ctx, c.width / c.heads, 0, GetParam());
        vk::Recorder rec(ctx);
        rec.begin();
        attn.record(rec, dqkv, dout, c.tokens, c.width, c.heads, c.tiles);
        rec.run();
        EXPECT_LE(max_abs_diff(dev.get(dout, want.data.size()), want.data), 2e-5)
            << c.tiles << " tiles, " << c.tokens << " tokens, " << c.heads << " heads";
    }
    EXPECT_THROW(ops::Attention(ctx, 30), vk::Error);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, AttentionVariants, ::testing::Values(ops::Variant::Cpu, ops::Variant::Gpu),
                         [](const auto& info) { return std::string(ops::variant_name(info.param)); });

TEST(RoadTokens, WritesTheLastTokensOfEachTile) {
    vk::Context& ctx = sio_test::context();
    const uint32_t d = 8, tokens = 5, first = 2, tiles = 2;
    std::vector<float> coeffs{1.0f, -2.0f, 0.5f, 3.0f, 0.0f, 1.0f}, w(3 * d), b(3 * d);
    for (uint32_t i = 0; i < 3 * d; ++i) w[i] = 0.1f * i, b[i] = -0.01f * i;
    Dev dev;
    const auto dc = dev.put(coeffs), dw = dev.put(w), db = dev.put(b),
               dh = dev.put(std::vector<float>(tiles * tokens * d, 5.0f));
    const ops::RoadTokens road(ctx, {1.0f, 2.0f, 4.0f});
    vk::Recorder rec(ctx);
    rec.begin();
    road.record(rec, dc, dw, db, dh, d, first, tokens, tiles);
    rec.run();
    const auto h = dev.get(dh, tiles * tokens * d);
    const float scale[3] = {1.0f, 2.0f, 4.0f};
    for (uint32_t t = 0; t < tiles; ++t)
        for (uint32_t tok = 0; tok < tokens; ++tok)
            for (uint32_t i = 0; i < d; ++i) {
                const float got = h[(t * tokens + tok) * d + i];
                if (tok < first || tok >= first + 3) {
                    EXPECT_EQ(got, 5.0f);
                } else {
                    const uint32_t k = tok - first;
                    EXPECT_NEAR(got, coeffs[t * 3 + k] * scale[k] * w[k * d + i] + b[k * d + i], 1e-6);
                }
            }
}

TEST(InputPrep, NormalizesBytesIntoPlanes) {
    vk::Context& ctx = sio_test::context();
    // 37 pixels: the byte-by-byte form; 64: whole words (4 pixels per invocation), as every real tile.
    for (const uint32_t pixels : {37u, 64u}) {
        const uint32_t tiles = 2;
        std::vector<uint8_t> bytes(pixels * tiles * 3);
        for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>((i * 37) % 256);
        vk::Arena arena(ctx);
        const auto din = arena.allocate(bytes.size() + 4), dx = arena.allocate(pixels * tiles * 3 * 4);
        vk::upload(ctx, din, bytes.data(), bytes.size());
        const ops::InputPrep prep(ctx, {0.5f, 0.25f, 0.0f}, {0.5f, 2.0f, 1.0f});
        vk::Recorder rec(ctx);
        rec.begin();
        prep.record(rec, din, dx, pixels, tiles);
        rec.run();
        std::vector<float> x(pixels * tiles * 3);
        vk::download(ctx, dx, x.data(), x.size() * 4);
        const float mean[3] = {0.5f, 0.25f, 0.0f}, sd[3] = {0.5f, 2.0f, 1.0f};
        for (uint32_t t = 0; t < tiles; ++t)
            for (uint32_t c = 0; c < 3; ++c)
                for (uint32_t p = 0; p < pixels; ++p)
                    EXPECT_NEAR(x[(t * 3 + c) * pixels + p],
                                (bytes[(t * pixels + p) * 3 + c] / 255.0f - mean[c]) / sd[c], 1e-6)
                        << pixels << " pixels, tile " << t << " channel " << c << " pixel " << p;
    }
}
