// ops::PatchEmbed against reference::patch_embed: the implicit path (CPU devices: the GEMM reads the patches from
// the image) and the unfolding one (im2col + GEMM), with and without the position table, over a padded image
// whose token blocks are longer than the patches (the road tokens follow them).
#include "engine/ops/patch_embed.h"
#include "engine/reference/patch_embed.h"
#include "op_harness.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

using namespace engine;
namespace ref = engine::reference;

namespace {

void run(ops::Variant variant, uint32_t P, bool positions) {
    vk::Context& ctx = sio_test::context();
    const uint32_t tiles = 3, C = 3, H = 3 * P, W = 5 * P, D = 20, K = C * P * P, M = (H / P) * (W / P);
    std::mt19937 rng(P * 2 + positions);
    const ref::Tensor x = sio_test::normal_tensor({tiles, C, H, W}, rng),
                      w = sio_test::normal_tensor({D, C, P, P}, rng), b = sio_test::normal_tensor({D}, rng),
                      pos = sio_test::normal_tensor({M, D}, rng);
    const ref::Tensor tokens = ref::patch_embed(x, w, &b);  // [tiles, M, D]

    ops::PatchEmbedSpec s;
    s.image.channels = C, s.image.height = H, s.image.width = W;
    s.image.cpitch = H * W + 8, s.image.tile_stride = C * s.image.cpitch + 4;  // padded: pitches are honoured
    s.patch = P, s.width = D, s.positions = positions;
    const ops::PatchEmbed op(ctx, s, variant);
    EXPECT_EQ(op.implicit(), ops::resolve(variant, ctx.info()) == ops::Variant::Cpu && P % 4 == 0);
    ASSERT_EQ(op.tokens(), M);

    std::vector<float> image(size_t(tiles) * s.image.tile_stride, 5.0f);  // 5: outside the view must not leak in
    for (uint32_t t = 0; t < tiles; ++t)
        for (uint32_t c = 0; c < C; ++c)
            for (uint32_t p = 0; p < H * W; ++p)
                image[t * s.image.tile_stride + c * s.image.cpitch + p] = x.data[(size_t(t) * C + c) * H * W + p];
    std::vector<float> weights(size_t(ops::pad4(K)) * D, 0.0f);  // B [k, d], k = (channel, ky, kx)
    for (uint32_t n = 0; n < D; ++n)
        for (uint32_t k = 0; k < K; ++k) weights[size_t(k) * D + n] = w.data[size_t(n) * K + k];
    const uint32_t stride = (M + 2) * D;  // two more rows per tile: the road tokens' (stay -99)
    sio_test::OpCase c{std::string(ops::variant_name(variant)) + " P=" + std::to_string(P) + (positions ? " +pos" : ""),
                       {sio_test::floats(image), sio_test::floats(weights), sio_test::floats(b.data),
                        sio_test::floats(pos.data), sio_test::Bytes(op.scratch_bytes(tiles))},
                       std::vector<float>(size_t(tiles) * stride, -99.0f),
                       std::vector<float>(size_t(tiles) * stride, -99.0f)};
    c.bounds.assign(c.expected.size(), 0.0);
    for (uint32_t t = 0; t < tiles; ++t)
        for (uint32_t m = 0; m < M; ++m)
            for (uint32_t n = 0; n < D; ++n) {
                const size_t i = size_t(t) * stride + m * D + n;
                c.expected[i] =
                    tokens.data[(size_t(t) * M + m) * D + n] + (positions ? pos.data[size_t(m) * D + n] : 0.0f);
                c.bounds[i] = 1e-4;
            }
    c.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        op.record(rec, in[0], in[1], in[2], in[3], in[4], out, tiles, stride);
    };
    EXPECT_TRUE(sio_test::run_case(c));
}

}  // namespace

TEST(PatchEmbed, MatchesTheReferenceOnBothPaths) {
    for (const ops::Variant v : {ops::Variant::Cpu, ops::Variant::Gpu})
        for (const uint32_t P : {4u, 8u, 6u})  // 6: not a multiple of 4, unfolded on every device
            for (const bool positions : {true, false}) run(v, P, positions);
}

TEST(PatchEmbed, RefusesPatchesThatDoNotTileTheImage) {
    ops::PatchEmbedSpec s;
    s.image.channels = 3, s.image.height = 10, s.image.width = 12, s.image.cpitch = 120, s.image.tile_stride = 360;
    s.patch = 4, s.width = 8;
    EXPECT_THROW(ops::PatchEmbed(sio_test::context(), s), vk::Error);
}
