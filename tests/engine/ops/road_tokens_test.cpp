// ops::RoadTokens against reference::road_token_embed: the three road tokens of each tile, the tile's other
// tokens untouched.
#include "engine/ops/road_tokens.h"

#include "engine/reference/road_tokens.h"
#include "op_harness.h"

using namespace engine;
namespace ref = engine::reference;

TEST(RoadTokens, WritesTheLastTokensOfEachTile) {
    const uint32_t d = 8, tokens = 5, first = 2, tiles = 2;
    const std::vector<float> coeffs{1.0f, -2.0f, 0.5f, 3.0f, 0.0f, 1.0f};
    ref::Tensor w({3, d}), b({3, d});
    for (uint32_t i = 0; i < 3 * d; ++i) w.data[i] = 0.1f * i, b.data[i] = -0.01f * i;
    const ref::Tensor road = ref::road_token_embed(coeffs, tiles, {1.0, 2.0, 4.0}, w, b);
    std::vector<float> expected(tiles * tokens * d, 5.0f);
    for (uint32_t t = 0; t < tiles; ++t)
        for (uint32_t k = 0; k < 3; ++k)
            for (uint32_t i = 0; i < d; ++i)
                expected[(t * tokens + first + k) * d + i] = road.data[(t * 3 + k) * d + i];
    const ops::RoadTokens op(sio_test::context(), {1.0f, 2.0f, 4.0f});
    sio_test::OpCase c{"2 tiles of 5 tokens",
                       {sio_test::floats(coeffs), sio_test::floats(w.data), sio_test::floats(b.data)},
                       std::vector<float>(tiles * tokens * d, 5.0f),
                       expected,
                       1e-6};
    c.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        op.record(rec, in[0], in[1], in[2], out, d, first, tokens, tiles);
    };
    EXPECT_TRUE(sio_test::run_case(c));
}
