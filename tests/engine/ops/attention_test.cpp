// ops::Attention (both kernel variants) against reference::scaled_dot_product_attention.
#include "engine/ops/attention.h"

#include "engine/reference/attention.h"
#include "op_harness.h"

using namespace engine;
namespace ref = engine::reference;

class AttentionVariants : public ::testing::TestWithParam<ops::Variant> {};

TEST_P(AttentionVariants, MatchesReferenceWithoutTheScoreMatrix) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(2);
    struct Case {
        uint32_t tiles, tokens, width, heads;
    };
    for (const Case k :
         {Case{1, 1, 8, 2}, Case{2, 7, 32, 1}, Case{2, 259, 128, 4}, Case{1, 65, 96, 3}, Case{3, 17, 24, 2}}) {
        const ref::Tensor q = sio_test::normal_tensor({k.tiles, k.tokens, k.width}, rng),
                          kk = sio_test::normal_tensor({k.tiles, k.tokens, k.width}, rng),
                          v = sio_test::normal_tensor({k.tiles, k.tokens, k.width}, rng);
        // The op reads one [rows, 3 * width] q|k|v buffer.
        std::vector<float> qkv(size_t(k.tiles) * k.tokens * 3 * k.width);
        for (size_t r = 0; r < size_t(k.tiles) * k.tokens; ++r)
            for (uint32_t i = 0; i < k.width; ++i) {
                qkv[r * 3 * k.width + i] = q.data[r * k.width + i];
                qkv[r * 3 * k.width + k.width + i] = kk.data[r * k.width + i];
                qkv[r * 3 * k.width + 2 * k.width + i] = v.data[r * k.width + i];
            }
        const ops::Attention attn(ctx, k.width / k.heads, 0, GetParam());
        sio_test::OpCase c{std::to_string(k.tiles) + " tiles, " + std::to_string(k.tokens) + " tokens, " +
                               std::to_string(k.heads) + " heads",
                           {sio_test::floats(qkv)},
                           sio_test::zeros(q.numel()),
                           ref::scaled_dot_product_attention(q, kk, v, k.heads).data,
                           2e-5};
        c.record = [&, k](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
            attn.record(rec, in[0], out, k.tokens, k.width, k.heads, k.tiles);
        };
        EXPECT_TRUE(sio_test::run_case(c));
    }
    EXPECT_THROW(ops::Attention(ctx, 30), vk::Error);
}

INSTANTIATE_TEST_SUITE_P(AllVariants, AttentionVariants, ::testing::Values(ops::Variant::Cpu, ops::Variant::Gpu),
                         [](const auto& info) { return std::string(ops::variant_name(info.param)); });
