// Data: the dataset format and its errors, augmentations that keep the road coefficients true, and a
// loader whose batches do not depend on thread timing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/train/augment.h"
#include "tools/train/dataset.h"
#include "tools/train/loader.h"
#include "tools/train/synthetic.h"
#include "train_test_util.h"

namespace sio_train {
namespace {

// A sample whose label channel 1 marks the road-shape curve y = c0 + c1 x + c2 x^2 (tile frame, half-tile
// units), one pixel per column, on a 1-valued road image.
Sample curve_sample(int64_t size, const std::vector<float>& c) {
    Sample s;
    s.size = size;
    s.coeffs = c;
    s.rgb.assign(static_cast<size_t>(size * size * 3), 120);
    s.lanes.assign(static_cast<size_t>(size * size * 3), 0);
    const double centre = (size - 1) / 2.0, half = size / 2.0;
    for (int64_t u = 0; u < size; ++u) {
        const double x = (u - centre) / half, y = c[0] + c[1] * x + c[2] * x * x;
        const int64_t v = std::lround(centre - y * half);
        if (v >= 0 && v < size) s.lanes[static_cast<size_t>((v * size + u) * 3 + 1)] = 1;
    }
    return s;
}

// Largest distance in pixels (along v) of a marked label pixel from the sample's own quadratic.
double worst_residual_px(const Sample& s) {
    const double centre = (s.size - 1) / 2.0, half = s.size / 2.0;
    double worst = 0;
    for (int64_t v = 0; v < s.size; ++v)
        for (int64_t u = 0; u < s.size; ++u) {
            if (!s.lanes[static_cast<size_t>((v * s.size + u) * 3 + 1)]) continue;
            const double x = (u - centre) / half, y = s.coeffs[0] + s.coeffs[1] * x + s.coeffs[2] * x * x;
            worst = std::max(worst, std::abs((centre - y * half) - v));
        }
    return worst;
}

TEST(Augment, FlipsAndZoomsKeepTheRoadCoefficientsTrue) {
    AugmentOptions o;
    o.scale_prob = 1.0;
    o.scale_jitter = 0.15;
    o.brightness = o.contrast = o.saturation = 0;
    o.blur_prob = 0;
    const std::vector<float> c{0.12f, -0.2f, 0.35f};
    int changed = 0;
    for (int64_t i = 0; i < 24; ++i) {
        Sample s = curve_sample(96, c);
        ASSERT_LT(worst_residual_px(s), 0.51);
        std::mt19937_64 rng = sample_rng(3, 0, i);
        augment(s, o, rng);
        changed += s.coeffs != c;
        // Bilinear zoom of a 1 px line plus the threshold widens it by up to a pixel on each side.
        EXPECT_LT(worst_residual_px(s), 1.6)
            << "sample " << i << " coeffs " << s.coeffs[0] << " " << s.coeffs[1] << " " << s.coeffs[2];
    }
    EXPECT_GT(changed, 12);
}

TEST(Augment, ColourAndBlurLeaveMaskedPixelsZeroAndLabelsAlone) {
    Sample s = curve_sample(32, {0, 0, 0});
    for (size_t i = 0; i < s.rgb.size() / 2; ++i) s.rgb[i] = 0;  // the top half is masked
    const std::vector<uint8_t> lanes = s.lanes;
    AugmentOptions o;
    o.flips = false;
    o.scale_prob = 0;
    o.blur_prob = 1;
    std::mt19937_64 rng = sample_rng(1, 2, 3);
    augment(s, o, rng);
    EXPECT_EQ(s.lanes, lanes);
    for (size_t i = 0; i < s.rgb.size() / 2; ++i) ASSERT_EQ(s.rgb[i], 0) << i;
    int nonzero = 0;
    for (size_t i = s.rgb.size() / 2; i < s.rgb.size(); i += 3)
        nonzero += (s.rgb[i] | s.rgb[i + 1] | s.rgb[i + 2]) != 0;
    EXPECT_EQ(nonzero, 32 * 16);
}

TEST(Augment, CoefficientTransformsAreInvolutionsOrInverse) {
    float c[3] = {0.3f, -0.4f, 0.5f};
    flip_coeffs_horizontal(c);
    flip_coeffs_horizontal(c);
    flip_coeffs_vertical(c);
    flip_coeffs_vertical(c);
    zoom_coeffs(c, 1.25);
    zoom_coeffs(c, 0.8);
    EXPECT_NEAR(c[0], 0.3f, 1e-6);
    EXPECT_NEAR(c[1], -0.4f, 1e-6);
    EXPECT_NEAR(c[2], 0.5f, 1e-6);
}

TEST(Dataset, ReadsTheSyntheticFormat) {
    testing::TempDir dir("dataset");
    make_synthetic(dir.str(), "train", 5, 32, 1);
    const Dataset d(dir.str(), "train", 32, 3);
    ASSERT_EQ(d.size(), 5);
    const Sample s = d.load(2);
    EXPECT_EQ(s.id, "syn00002");
    EXPECT_EQ(s.rgb.size(), 32u * 32u * 3u);
    EXPECT_EQ(s.coeffs.size(), 3u);
    EXPECT_GE(s.lane_count, 2);
    int64_t lane_px = 0;
    for (const uint8_t v : s.lanes) {
        ASSERT_LE(v, 1);
        lane_px += v;
    }
    EXPECT_GT(lane_px, 30);
}

TEST(Dataset, NamesTheBadFile) {
    testing::TempDir dir("dataset_bad");
    EXPECT_THROW(Dataset(dir.str(), "train", 32, 3), Error);
    make_synthetic(dir.str(), "train", 2, 32, 1);
    EXPECT_THROW(Dataset(dir.str(), "train", 64, 3).load(0), Error);  // wrong size
    std::ofstream((dir.path() / "train" / "syn00001.json").string()) << "{\"coeffs\": [1, 2]}";
    try {
        Dataset(dir.str(), "train", 32, 3).load(1);
        FAIL() << "no error";
    } catch (const Error& e) { EXPECT_NE(std::string(e.what()).find("syn00001.json"), std::string::npos) << e.what(); }
    std::filesystem::remove(dir.path() / "train" / "syn00000.lanes.png");
    EXPECT_THROW(Dataset(dir.str(), "train", 32, 3), Error);
    EXPECT_NO_THROW(Dataset(dir.str(), "train", 32, 3, false));
}

TEST(Dataset, ReadsAnIgnoreMaskWherePresent) {
    testing::TempDir dir("dataset_ignore");
    make_synthetic(dir.str(), "train", 4, 32, 3);
    // Sample 1 gets an ignore mask: its white solid label channel, grown by a pixel (0 / 255 on disk).
    const Dataset before(dir.str(), "train", 32, 3);
    EXPECT_FALSE(before.has_ignore(1));
    Sample s1 = before.load(1);
    cv::Mat mask(32, 32, CV_8UC1, cv::Scalar(0));
    for (int64_t k = 0; k < 32 * 32; ++k) mask.data[k] = s1.lanes[static_cast<size_t>(3 * k + 1)] ? 255 : 0;
    cv::dilate(mask, mask, cv::Mat());
    ASSERT_GT(cv::countNonZero(mask), 0);
    ASSERT_TRUE(cv::imwrite((dir.path() / "train" / (s1.id + ".ignore.png")).string(), mask));
    const Dataset d(dir.str(), "train", 32, 3);
    EXPECT_TRUE(d.has_ignore(1));
    EXPECT_FALSE(d.has_ignore(0));
    EXPECT_TRUE(d.load(0).ignore.empty());
    EXPECT_TRUE(d.load(1, false).ignore.empty());  // inference reads no labels
    Sample s = d.load(1);
    ASSERT_EQ(s.ignore.size(), 32u * 32u);
    for (int64_t k = 0; k < 32 * 32; ++k) ASSERT_EQ(s.ignore[static_cast<size_t>(k)], mask.data[k] ? 1 : 0);
    // Augmentation moves the mask with the label: the ignored pixels still cover the white solid line.
    AugmentOptions ao;
    ao.scale_prob = 1.0;
    for (uint64_t seed = 0; seed < 8; ++seed) {
        Sample a = d.load(1);
        std::mt19937_64 rng = sample_rng(seed, 0, 1);
        augment(a, ao, rng);
        int64_t label_px = 0;
        for (int64_t k = 0; k < 32 * 32; ++k) {
            const bool lane = a.lanes[static_cast<size_t>(3 * k + 1)] != 0;
            label_px += lane;
            if (lane) { ASSERT_EQ(a.ignore[static_cast<size_t>(k)], 1) << "seed " << seed << " pixel " << k; }
            ASSERT_LE(a.ignore[static_cast<size_t>(k)], 1);
        }
        EXPECT_GT(label_px, 0);
    }
    // A batch carries [B, 1, H, W] with zeros for the samples without a mask; none at all: undefined.
    LoaderOptions o;
    o.batch_size = 2;
    o.shuffle = false;
    BatchLoader loader(d, o);
    const std::optional<Batch> b0 = loader.next(), b1 = loader.next();
    ASSERT_TRUE(b0 && b1);
    ASSERT_TRUE(b0->ignore.defined());
    EXPECT_EQ(b0->ignore.sizes().vec(), (std::vector<int64_t>{2, 1, 32, 32}));
    EXPECT_EQ(b0->ignore[0].sum().item<double>(), 0.0);
    EXPECT_EQ(b0->ignore[1].sum().item<double>(), static_cast<double>(cv::countNonZero(mask)));
    EXPECT_FALSE(b1->ignore.defined());
}

TEST(Dataset, ReadsAPerClassIgnoreMask) {
    testing::TempDir dir("dataset_ignore_rgb");
    make_synthetic(dir.str(), "train", 3, 32, 3);
    const Dataset before(dir.str(), "train", 32, 3);
    // Sample 0: a one-plane mask (a square); sample 1: RGB, R (white broken) the square, G (white solid)
    // everywhere, B (yellow) nothing - written in OpenCV's BGR order, read back with channel c = class c.
    cv::Mat square(32, 32, CV_8UC1, cv::Scalar(0));
    square(cv::Rect(4, 6, 9, 5)).setTo(255);
    const cv::Mat all(32, 32, CV_8UC1, cv::Scalar(255)), none(32, 32, CV_8UC1, cv::Scalar(0));
    cv::Mat rgb;
    cv::merge(std::vector<cv::Mat>{none, all, square}, rgb);  // B, G, R
    ASSERT_TRUE(cv::imwrite((dir.path() / "train" / (before.id(0) + ".ignore.png")).string(), square));
    ASSERT_TRUE(cv::imwrite((dir.path() / "train" / (before.id(1) + ".ignore.png")).string(), rgb));
    const Dataset d(dir.str(), "train", 32, 3);
    const Sample s0 = d.load(0), s1 = d.load(1);
    EXPECT_EQ(s0.ignore_channels, 1);
    ASSERT_EQ(s1.ignore_channels, 3);
    ASSERT_EQ(s1.ignore.size(), 32u * 32u * 3u);
    for (int64_t k = 0; k < 32 * 32; ++k) {
        ASSERT_EQ(s1.ignore[static_cast<size_t>(3 * k)], square.data[k] ? 1 : 0) << "class 0, pixel " << k;
        ASSERT_EQ(s1.ignore[static_cast<size_t>(3 * k + 1)], 1) << "class 1, pixel " << k;
        ASSERT_EQ(s1.ignore[static_cast<size_t>(3 * k + 2)], 0) << "class 2, pixel " << k;
    }
    // Flips and zoom keep the planes apart (the solid plane stays everywhere inside, yellow nowhere).
    AugmentOptions ao;
    ao.scale_prob = 1.0;
    for (uint64_t seed = 0; seed < 4; ++seed) {
        Sample a = d.load(1);
        std::mt19937_64 rng = sample_rng(seed, 0, 1);
        augment(a, ao, rng);
        ASSERT_EQ(a.ignore.size(), 32u * 32u * 3u);
        int64_t yellow = 0, solid = 0;
        for (int64_t k = 0; k < 32 * 32; ++k)
            yellow += a.ignore[static_cast<size_t>(3 * k + 2)], solid += a.ignore[static_cast<size_t>(3 * k + 1)];
        EXPECT_EQ(yellow, 0) << "seed " << seed;
        EXPECT_GT(solid, 32 * 32 / 2) << "seed " << seed;
    }
    // A batch mixing both: [B, 3, H, W], the one-plane mask repeated in every class, zeros without a mask.
    LoaderOptions o;
    o.batch_size = 3;
    o.shuffle = false;
    BatchLoader loader(d, o);
    const std::optional<Batch> b = loader.next();
    ASSERT_TRUE(b && b->ignore.defined());
    ASSERT_EQ(b->ignore.sizes().vec(), (std::vector<int64_t>{3, 3, 32, 32}));
    const double sq = static_cast<double>(cv::countNonZero(square));
    for (int64_t c = 0; c < 3; ++c) EXPECT_EQ(b->ignore[0][c].sum().item<double>(), sq) << "class " << c;
    EXPECT_EQ(b->ignore[1][0].sum().item<double>(), sq);
    EXPECT_EQ(b->ignore[1][1].sum().item<double>(), 32.0 * 32.0);
    EXPECT_EQ(b->ignore[1][2].sum().item<double>(), 0.0);
    EXPECT_EQ(b->ignore[2].sum().item<double>(), 0.0);
}

TEST(Loader, BatchesAreTheSameForAnyThreadCountAndResumePoint) {
    testing::TempDir dir("loader");
    make_synthetic(dir.str(), "train", 11, 32, 2);
    const Dataset d(dir.str(), "train", 32, 3);
    const auto collect = [&](int64_t threads, int64_t first_batch) {
        LoaderOptions o;
        o.batch_size = 3;
        o.threads = threads;
        o.augment = true;
        o.seed = 9;
        o.epoch = 4;
        o.first_batch = first_batch;
        BatchLoader loader(d, o);
        std::vector<Batch> out;
        while (auto b = loader.next()) out.push_back(std::move(*b));
        return out;
    };
    const std::vector<Batch> a = collect(1, 0), b = collect(3, 0), c = collect(2, 2);
    ASSERT_EQ(a.size(), 4u);  // 11 samples in batches of 3, the last partial
    ASSERT_EQ(b.size(), 4u);
    ASSERT_EQ(c.size(), 2u);
    EXPECT_EQ(a[3].rgb.size(0), 2);
    for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].ids, b[i].ids);
        EXPECT_TRUE(torch::equal(a[i].rgb, b[i].rgb));
        EXPECT_TRUE(torch::equal(a[i].lanes, b[i].lanes));
        EXPECT_TRUE(torch::equal(a[i].coeffs, b[i].coeffs));
    }
    EXPECT_EQ(a[2].ids, c[0].ids);
    EXPECT_TRUE(torch::equal(a[3].rgb, c[1].rgb));
    // Another epoch is another order.
    EXPECT_NE(epoch_order(11, 9, 4, true), epoch_order(11, 9, 5, true));
}

}  // namespace
}  // namespace sio_train
