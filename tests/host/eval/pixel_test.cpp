#include "host/eval/pixel.h"

#include <gtest/gtest.h>

#include <vector>

#include "host/eval/error.h"

using namespace host::eval;

namespace {

// docs/METRICS.md, "Worked example: pixel metrics": a 2 x 2 image, HWC, pixels in row-major order.
const std::vector<float> kProbHwc = {0.9f, 0.1f, 0.0f, 0.6f, 0.7f, 0.0f, 0.2f, 0.0f, 0.4f, 0.0f, 0.0f, 0.8f};
const std::vector<uint8_t> kLabelHwc = {1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};

template <typename T>
std::vector<T> to_chw(const std::vector<T>& hwc, size_t pixels) {
    std::vector<T> chw(hwc.size());
    for (size_t p = 0; p < pixels; ++p)
        for (size_t c = 0; c < 3; ++c) chw[c * pixels + p] = hwc[p * 3 + c];
    return chw;
}

}  // namespace

TEST(Pixel, WorkedExample) {
    PixelAccumulator acc;
    acc.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2);
    const PixelMetrics m = acc.result();
    EXPECT_EQ(m.images, 1);
    const PixelCounts& wb = m.per_class[0];
    EXPECT_EQ(wb.tp, 1);
    EXPECT_EQ(wb.fp, 1);
    EXPECT_EQ(wb.fn, 0);
    EXPECT_EQ(wb.tn, 2);
    EXPECT_DOUBLE_EQ(wb.accuracy_pct(), 75.0);
    EXPECT_DOUBLE_EQ(wb.iou(), 0.5);
    EXPECT_DOUBLE_EQ(wb.lane_ratio_pct(), 25.0);
    EXPECT_DOUBLE_EQ(m.per_class[1].accuracy_pct(), 100.0);
    EXPECT_DOUBLE_EQ(m.per_class[1].iou(), 1.0);
    EXPECT_DOUBLE_EQ(m.per_class[2].accuracy_pct(), 50.0);
    EXPECT_DOUBLE_EQ(m.per_class[2].iou(), 0.0);
    EXPECT_DOUBLE_EQ(m.accuracy_total_pct, 75.0);
    EXPECT_DOUBLE_EQ(m.miou_total, 0.5);
    EXPECT_DOUBLE_EQ(m.lane_ratio_total_pct, 25.0);
}

TEST(Pixel, ArgmaxAndThreshold) {
    PixelOptions o;
    o.argmax = true;
    PixelAccumulator acc(o);
    acc.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2);
    PixelMetrics m = acc.result();
    EXPECT_EQ(m.per_class[0].fp, 0);  // pixel (0, 1) is white solid by argmax
    EXPECT_DOUBLE_EQ(m.per_class[0].iou(), 1.0);
    EXPECT_NEAR(m.accuracy_total_pct, 1000.0 / 12.0, 1e-12);
    EXPECT_NEAR(m.miou_total, 2.0 / 3.0, 1e-12);
    o = {};
    o.threshold = 0.3f;  // now pixel (1, 0) is yellow: yellow perfect
    PixelAccumulator low(o);
    low.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2);
    m = low.result();
    EXPECT_EQ(m.per_class[2].tp, 1);
    EXPECT_EQ(m.per_class[2].fp, 1);
    EXPECT_DOUBLE_EQ(m.per_class[2].iou(), 0.5);
}

TEST(Pixel, LayoutsAndLabelTypesAgree) {
    PixelAccumulator a, b, c;
    a.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2);
    b.add(to_chw(kProbHwc, 4), Layout::kCHW, kLabelHwc, Layout::kHWC, 2, 2);
    std::vector<float> soft(kLabelHwc.begin(), kLabelHwc.end());
    for (float& v : soft) v = v > 0 ? 0.7f : 0.2f;  // float labels: lane when >= 0.5
    c.add(kProbHwc, Layout::kHWC, to_chw(soft, 4), Layout::kCHW, 2, 2);
    for (size_t k = 0; k < 3; ++k) {
        EXPECT_EQ(a.result().per_class[k].tp, b.result().per_class[k].tp);
        EXPECT_EQ(a.result().per_class[k].fp, b.result().per_class[k].fp);
        EXPECT_EQ(a.result().per_class[k].tp, c.result().per_class[k].tp);
        EXPECT_EQ(a.result().per_class[k].fn, c.result().per_class[k].fn);
    }
}

TEST(Pixel, AccumulatesOverImages) {
    PixelAccumulator acc, other;
    acc.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2);
    const std::vector<float> zeros(12, 0.0f);
    const std::vector<uint8_t> none(12, 0);
    other.add(zeros, Layout::kHWC, none, Layout::kHWC, 2, 2);  // an empty image: only true negatives
    acc.merge(other);
    const PixelMetrics m = acc.result();
    EXPECT_EQ(m.images, 2);
    EXPECT_DOUBLE_EQ(m.per_class[0].accuracy_pct(), 87.5);  // (3 + 4) / 8
    EXPECT_DOUBLE_EQ(m.per_class[0].iou(), 0.5);            // IoU over all pixels, not a mean of images
    EXPECT_DOUBLE_EQ(m.per_class[0].lane_ratio_pct(), 12.5);
    EXPECT_DOUBLE_EQ(m.accuracy_total_pct, 100.0 * 21.0 / 24.0);
    // A class with no lane pixel anywhere is left out of the mean IoU.
    PixelAccumulator empty;
    empty.add(zeros, Layout::kHWC, none, Layout::kHWC, 2, 2);
    EXPECT_TRUE(std::isnan(empty.result().miou_total));
    EXPECT_TRUE(std::isnan(empty.result().per_class[1].iou()));
    PixelOptions o;
    o.threshold = 0.9f;
    EXPECT_THROW(acc.merge(PixelAccumulator(o)), Error);
}

TEST(Pixel, BadInput) {
    PixelAccumulator acc;
    EXPECT_THROW(acc.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 3, 2), Error);
    EXPECT_THROW(acc.add(kProbHwc, Layout::kHWC, kLabelHwc, Layout::kHWC, 0, 2), Error);
    std::vector<float> nan = kProbHwc;
    nan[4] = std::nanf("");
    EXPECT_THROW(acc.add(nan, Layout::kHWC, kLabelHwc, Layout::kHWC, 2, 2), Error);
    EXPECT_EQ(acc.result().images, 0);
}
