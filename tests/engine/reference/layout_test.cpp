// Layout references: token/image round trips, concatenation, flatten.
#include "engine/reference/layout.h"

#include <gtest/gtest.h>

#include "test_util.h"

namespace engine::reference {
namespace {

using testing::random_tensor;

TEST(Layout, TokensFollowRowMajorGridOrder) {
    Tensor x({1, 2, 2, 3});
    for (int64_t k = 0; k < x.numel(); ++k) x.data[k] = static_cast<float>(k);
    const Tensor t = image_to_tokens(x);
    ASSERT_EQ(t.shape, (Shape{1, 6, 2}));
    // token 4 = (y 1, x 1): channel 0 value 4, channel 1 value 6 + 4
    EXPECT_EQ(t.data[4 * 2], 4.0f);
    EXPECT_EQ(t.data[4 * 2 + 1], 10.0f);
    EXPECT_EQ(tokens_to_image(t, 2, 3).data, x.data);
    EXPECT_THROW(tokens_to_image(t, 3, 3), Error);
}

TEST(Layout, RoundTripsOnOddShapes) {
    std::mt19937 rng(30);
    const Tensor x = random_tensor({2, 7, 13, 5}, rng);
    EXPECT_EQ(tokens_to_image(image_to_tokens(x), 13, 5).data, x.data);
    const Tensor s = slice_tokens(image_to_tokens(x), 3, 4);
    EXPECT_EQ(s.shape, (Shape{2, 4, 7}));
    EXPECT_EQ(s.data[0], image_to_tokens(x).data[3 * 7]);
    EXPECT_THROW(slice_tokens(image_to_tokens(x), 60, 6), Error);
}

TEST(Layout, ConcatChannelsInterleavesPerSample) {
    const Tensor a({2, 1, 1, 2}, std::vector<float>{1, 2, 3, 4}),
        b({2, 2, 1, 2}, std::vector<float>{5, 6, 7, 8, 9, 10, 11, 12});
    const Tensor c = concat_channels({&a, &b});
    EXPECT_EQ(c.shape, (Shape{2, 3, 1, 2}));
    EXPECT_EQ(c.data, (std::vector<float>{1, 2, 5, 6, 7, 8, 3, 4, 9, 10, 11, 12}));
    const Tensor bad({2, 1, 2, 2});
    EXPECT_THROW(concat_channels({&a, &bad}), Error);
}

TEST(Layout, FlattenKeepsBatchAndOrder) {
    std::mt19937 rng(31);
    const Tensor x = random_tensor({3, 4, 5, 6}, rng);
    const Tensor f = flatten(x);
    EXPECT_EQ(f.shape, (Shape{3, 120}));
    EXPECT_EQ(f.data, x.data);
    EXPECT_THROW(reshape(x, {7, 7}), Error);
}

}  // namespace
}  // namespace engine::reference

#include "engine/reference/embed.h"
#include "engine/reference/road_tokens.h"

namespace engine::reference {
namespace {

TEST(Embed, RoadTokensAreScaledCoefficientTimesWeightPlusBias) {
    const std::vector<float> coeffs{2.0f, -1.0f, 0.5f, 0.0f, 1.0f, 3.0f};  // 2 samples x 3
    const Tensor w({3, 2}, std::vector<float>{1, 2, 3, 4, 5, 6}), b({3, 2}, std::vector<float>{0.5f, 0, 0, 0, 0, -1});
    const Tensor t = road_token_embed(coeffs, 2, {1.0, 2.0, 0.5}, w, b);
    ASSERT_EQ(t.shape, (Shape{2, 3, 2}));
    // sample 0: 2 * [1 2] + [0.5 0]; -2 * [3 4]; 0.25 * [5 6] + [0 -1]
    EXPECT_EQ(t.data, (std::vector<float>{2.5f, 4, -6, -8, 1.25f, 0.5f, 0.5f, 0, 6, 8, 7.5f, 8}));
    EXPECT_THROW(road_token_embed(coeffs, 3, {1.0, 2.0, 0.5}, w, b), Error);
}

TEST(Embed, PositionTableIsAddedToEverySample) {
    Tensor tokens({2, 2, 2}, 1.0f);
    add_position_embed(tokens, Tensor({2, 2}, std::vector<float>{0, 1, 2, 3}));
    EXPECT_EQ(tokens.data, (std::vector<float>{1, 2, 3, 4, 1, 2, 3, 4}));
    EXPECT_THROW(add_position_embed(tokens, Tensor({3, 2})), Error);
    EXPECT_THROW(add_inplace(tokens, Tensor({2, 2})), Error);
}

}  // namespace
}  // namespace engine::reference
