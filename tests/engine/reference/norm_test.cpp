// Normalisation references: statistical properties and agreement between equivalent forms.
#include "engine/reference/layernorm.h"
#include "engine/reference/norm.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace engine::reference {
namespace {

using testing::max_abs_diff;
using testing::random_tensor;

TEST(LayerNorm, RowsHaveZeroMeanAndUnitVariance) {
    std::mt19937 rng(3);
    for (const int64_t c : {1, 7, 65, 784}) {
        const Tensor x = random_tensor({3, 5, c}, rng, -4.0f, 10.0f);
        const Tensor y = layer_norm(x, Tensor({c}, 1.0f), Tensor({c}, 0.0f), 1e-5);
        for (int64_t r = 0; r < 15; ++r) {
            double mean = 0.0, sq = 0.0;
            for (int64_t i = 0; i < c; ++i) mean += y.data[r * c + i];
            mean /= static_cast<double>(c);
            for (int64_t i = 0; i < c; ++i) sq += (y.data[r * c + i] - mean) * (y.data[r * c + i] - mean);
            EXPECT_NEAR(mean, 0.0, 1e-6);
            if (c > 1) { EXPECT_NEAR(sq / static_cast<double>(c), 1.0, 1e-4) << "c=" << c; }
        }
    }
}

TEST(LayerNorm, InvariantToShiftAndScaleAndAppliesAffine) {
    std::mt19937 rng(4);
    const int64_t c = 13;
    const Tensor x = random_tensor({7, c}, rng), g = random_tensor({c}, rng), b = random_tensor({c}, rng);
    Tensor x2 = x;
    for (float& v : x2.data) v = 3.0f * v + 5.0f;
    const Tensor y = layer_norm(x, g, b, 1e-12), y2 = layer_norm(x2, g, b, 1e-12);
    EXPECT_LE(max_abs_diff(y, y2), 1e-5);
    // Hand case: [1, 3] -> [-1, 1] before the affine step.
    const Tensor h = layer_norm(Tensor({1, 2}, std::vector<float>{1, 3}), Tensor({2}, std::vector<float>{2, 3}),
                                Tensor({2}, std::vector<float>{0.5f, -0.5f}), 0.0);
    EXPECT_NEAR(h.data[0], -1.5, 1e-6);
    EXPECT_NEAR(h.data[1], 2.5, 1e-6);
}

TEST(LayerNorm, EpsilonDominatesConstantRows) {
    const Tensor y = layer_norm(Tensor({1, 4}, 2.0f), Tensor({4}, 1.0f), Tensor({4}, 0.25f), 1e-5);
    for (const float v : y.data) EXPECT_EQ(v, 0.25f);
}

TEST(GroupNorm, OneGroupEqualsLayerNormOverTheSample) {
    std::mt19937 rng(5);
    const Tensor x = random_tensor({2, 6, 5, 7}, rng);
    const Tensor y = group_norm(x, 1, Tensor({6}, 1.0f), Tensor({6}, 0.0f), 1e-5);
    Tensor flat = x;
    flat.shape = {2, 6 * 5 * 7};
    Tensor ln = layer_norm(flat, Tensor({210}, 1.0f), Tensor({210}, 0.0f), 1e-5);
    ln.shape = x.shape;
    EXPECT_LE(max_abs_diff(y, ln), 1e-6);
    EXPECT_THROW(group_norm(x, 4, Tensor({6}, 1.0f), Tensor({6}, 0.0f), 1e-5), Error);
}

TEST(InstanceNorm, EachChannelIsNormalisedThenScaled) {
    std::mt19937 rng(6);
    const int64_t c = 3, hw = 13 * 11;
    const Tensor x = random_tensor({2, c, 13, 11}, rng, 0.0f, 9.0f);
    const Tensor g({c}, std::vector<float>{1, 2, 3}), b({c}, std::vector<float>{0, 1, -1});
    const Tensor y = instance_norm(x, g, b, 1e-5);
    for (int64_t n = 0; n < 2; ++n)
        for (int64_t ch = 0; ch < c; ++ch) {
            double mean = 0.0, sq = 0.0;
            for (int64_t k = 0; k < hw; ++k) mean += y.data[(n * c + ch) * hw + k];
            mean /= hw;
            for (int64_t k = 0; k < hw; ++k) sq += std::pow(y.data[(n * c + ch) * hw + k] - mean, 2);
            EXPECT_NEAR(mean, b.data[ch], 1e-5);
            EXPECT_NEAR(std::sqrt(sq / hw), g.data[ch], 1e-4);
        }
}

TEST(BatchNorm, HandComputed) {
    const Tensor x({1, 1, 1, 2}, std::vector<float>{1, 5});
    const Tensor y =
        batch_norm_inference(x, Tensor({1}, 2.0f), Tensor({1}, 1.0f), Tensor({1}, 3.0f), Tensor({1}, 4.0f), 0.0);
    EXPECT_EQ(y.data, (std::vector<float>{-1.0f, 3.0f}));  // (x - 3) / sqrt(4) * 2 + 1
}

}  // namespace
}  // namespace engine::reference
