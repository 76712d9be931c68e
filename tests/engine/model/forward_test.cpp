// The reference forward: lite at batch 1 and 2, determinism, batch independence, folded vs unfolded norms,
// FLOP accounting, and every norm / up-step variant on the tiny config.
#include "engine/model/forward.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/reference/parallel.h"
#include "model_test_util.h"

namespace engine::model {
namespace {

using reference::Tensor;
using testing::random_tiles;
using testing::tiny_config;

double max_abs_diff(const Tensor& a, const Tensor& b) {
    double m = a.shape == b.shape ? 0.0 : INFINITY;
    for (size_t i = 0; m < INFINITY && i < a.data.size(); ++i) m = std::max(m, std::abs(double(a.data[i]) - b.data[i]));
    return m;
}

void expect_probabilities(const Tensor& y) {
    for (const float v : y.data) {
        ASSERT_TRUE(std::isfinite(v));
        ASSERT_GT(v, 0.0f);
        ASSERT_LT(v, 1.0f);
    }
}

TEST(Forward, LiteAtBatchOneAndTwo) {
    const SioNetConfig c = lite_config();
    const Weights w = random_weights(c, 1);
    const auto tiles = random_tiles(c, 2, 2);
    FlopCount flops;
    const Tensor y2 = forward(w, tiles.batch(2), {.flops = &flops});
    ASSERT_EQ(y2.shape, (reference::Shape{2, 3, 256, 256}));
    expect_probabilities(y2);
    // Every tile is computed on its own: tile 0 of the batch equals the same tile alone, bit for bit.
    const Tensor y1 = forward(w, tiles.batch(1));
    ASSERT_EQ(y1.shape, (reference::Shape{1, 3, 256, 256}));
    EXPECT_TRUE(std::equal(y1.data.begin(), y1.data.end(), y2.data.begin()));
    // The outputs are not constant: the random network has to pass information through.
    const auto [lo, hi] = std::minmax_element(y2.data.begin(), y2.data.end());
    EXPECT_GT(*hi - *lo, 0.05f);
    // The counter measured from the op shapes equals the analytic count, per tile.
    for (const auto& [kind, f] : count_flops(c)) EXPECT_DOUBLE_EQ(flops.at(kind), 2.0 * f) << kind;
}

TEST(Forward, DeterministicAndSensitiveToTheRoadCoefficients) {
    const SioNetConfig c = tiny_config();
    const Weights w = random_weights(c, 3);
    auto tiles = random_tiles(c, 1, 4);
    const Tensor a = forward(w, tiles.batch(1)), b = forward(random_weights(c, 3), tiles.batch(1));
    EXPECT_EQ(a.data, b.data);
    tiles.coeffs[1] += 0.5f;
    EXPECT_GT(max_abs_diff(forward(w, tiles.batch(1)), a), 1e-4);
}

TEST(Forward, FoldedBatchNormMatchesTheDefinition) {
    const SioNetConfig c = lite_config();
    const Weights w = random_weights(c, 5);
    const auto tiles = random_tiles(c, 1, 6);
    const Tensor plain = forward(w, tiles.batch(1));
    const Tensor folded = forward(w, tiles.batch(1), {.fold_batch_norm = true});
    EXPECT_LE(max_abs_diff(plain, folded), 1e-5);
}

TEST(Forward, EveryNormAndUpStepVariantRunsAndFoldsConsistently) {
    for (const NormKind norm : {NormKind::batch, NormKind::group, NormKind::instance, NormKind::none}) {
        for (const UpKind up : {UpKind::conv_pixel_shuffle, UpKind::conv_transpose}) {
            SioNetConfig c = tiny_config();
            c.norm = c.reducer_norm = norm;
            c.up_kind = up;
            c.activation = Activation::leaky_relu;
            c.pos_encoding = norm == NormKind::none ? PosEncoding::none : PosEncoding::learned;
            const Weights w = random_weights(c, 7);
            const auto tiles = random_tiles(c, 3, 8);
            FlopCount flops;
            const Tensor y = forward(w, tiles.batch(3), {.flops = &flops});
            ASSERT_EQ(y.shape, (reference::Shape{3, 3, 32, 32}));
            expect_probabilities(y);
            EXPECT_LE(max_abs_diff(y, forward(w, tiles.batch(3), {.fold_batch_norm = true})), 1e-5)
                << norm_name(norm) << " " << up_kind_name(up);
            for (const auto& [kind, f] : count_flops(c)) EXPECT_DOUBLE_EQ(flops.at(kind), 3.0 * f) << kind;
        }
    }
}

TEST(Forward, TraceNamesTheIntermediateActivations) {
    const SioNetConfig c = tiny_config();
    const Weights w = random_weights(c, 9);
    const auto tiles = random_tiles(c, 1, 10);
    std::map<std::string, Tensor> trace;
    const Tensor y = forward(w, tiles.batch(1), {.trace = &trace});
    EXPECT_EQ(trace.at("transformer.embed").shape, (reference::Shape{1, 19, 16}));
    EXPECT_EQ(trace.at("transformer.out").shape, (reference::Shape{1, 19, 16}));
    EXPECT_EQ(trace.at("reducer.out").shape, (reference::Shape{1, 6, 4, 4}));
    EXPECT_EQ(trace.at("cnn_enc.2").shape, (reference::Shape{1, 8, 4, 4}));
    EXPECT_EQ(trace.at("decoder.0").shape, (reference::Shape{1, 8, 8, 8}));
    EXPECT_EQ(trace.at("decoder.2").data, y.data);
}

// ~575 GFLOP: minutes on 2 cores, so not part of the suite. Run with
// model_test --gtest_also_run_disabled_tests --gtest_filter='*Paper*'.
TEST(Forward, DISABLED_PaperAtBatchOne) {
    reference::set_reference_threads(2);
    const SioNetConfig c = paper_config();
    const Weights w = random_weights(c, 11);
    const auto tiles = random_tiles(c, 1, 12);
    FlopCount flops;
    const Tensor y = forward(w, tiles.batch(1), {.fold_batch_norm = true, .flops = &flops});
    reference::set_reference_threads(1);
    ASSERT_EQ(y.shape, (reference::Shape{1, 3, 256, 256}));
    expect_probabilities(y);
    EXPECT_NEAR(total(flops) / 1e9, 574.9, 0.1);
}

TEST(NormalizeInput, MapsBytesWithMeanAndStdAndChecksSizes) {
    SioNetConfig c = tiny_config();
    c.input_mean = {0.5, 0.0, 1.0};
    c.input_std = {0.5, 1.0, 0.25};
    std::vector<uint8_t> rgb(32 * 32 * 3, 0);
    rgb[0] = 255;                    // pixel (0, 0), red
    rgb[3 * (32 * 1 + 2) + 1] = 51;  // pixel (row 1, col 2), green
    const std::vector<float> coeffs(3, 0.0f);
    const Tensor x = normalize_input(c, {1, rgb, coeffs});
    EXPECT_FLOAT_EQ(x.data[0], 1.0f);                 // (1 - 0.5) / 0.5
    EXPECT_FLOAT_EQ(x.data[1], -1.0f);                // (0 - 0.5) / 0.5
    EXPECT_FLOAT_EQ(x.data[32 * 32 + 32 + 2], 0.2f);  // 51 / 255
    EXPECT_FLOAT_EQ(x.data[2 * 32 * 32], -4.0f);      // (0 - 1) / 0.25
    EXPECT_THROW(normalize_input(c, {2, rgb, coeffs}), Error);
}

}  // namespace
}  // namespace engine::model
