#include "tools/train/show.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tools/train/dataset.h"

namespace sio_train {
namespace {

// RGB colours of the classes (white broken, white solid, yellow), drawn in this order.
const cv::Vec3b kClassRgb[3] = {{0, 255, 255}, {255, 255, 255}, {255, 220, 0}};

// classes: nonzero = class present, element (k, i) at k * class_stride + i * pixel_stride (planar CHW: strides
// H W and 1; interleaved HWC: 1 and 3). Paints them over a copy of the image (RGB).
cv::Mat overlay(const cv::Mat& rgb, const uint8_t* classes, int64_t size, int64_t class_stride, int64_t pixel_stride) {
    cv::Mat out = rgb.clone();
    for (int k = 0; k < 3; ++k)
        for (int64_t i = 0; i < size * size; ++i)
            if (classes[k * class_stride + i * pixel_stride])
                out.at<cv::Vec3b>(static_cast<int>(i / size), static_cast<int>(i % size)) = kClassRgb[k];
    return out;
}

// Pixels no class scores (<id>.ignore.png: one plane, or all three of a per-class mask) tinted magenta, half way.
void tint_ignored(cv::Mat& rgb, const Sample& smp, int64_t size) {
    if (smp.ignore.empty() || smp.ignore_channels < 1) return;
    const int64_t ch = smp.ignore_channels;
    for (int64_t i = 0; i < size * size; ++i) {
        bool all = true;
        for (int64_t k = 0; k < ch; ++k) all = all && smp.ignore[static_cast<size_t>(i * ch + k)] != 0;
        if (!all) continue;
        cv::Vec3b& px = rgb.at<cv::Vec3b>(static_cast<int>(i / size), static_cast<int>(i % size));
        px = cv::Vec3b(static_cast<uchar>((px[0] + 255) / 2), static_cast<uchar>(px[1] / 2),
                       static_cast<uchar>((px[2] + 255) / 2));
    }
}

}  // namespace

int64_t show_predictions(SioNetImpl& model, const ShowOptions& o) {
    const SioNetConfig& c = model.config();
    const Dataset data(o.data_dir, o.split, c.image_size, c.road_coefficients, true);
    std::vector<int64_t> picks = o.samples;
    if (picks.empty())
        for (int64_t i = 0; i < std::min(o.count, data.size()); ++i) picks.push_back(i);
    for (const int64_t i : picks)
        if (i < 0 || i >= data.size())
            throw Error(data.dir() + ": sample " + std::to_string(i) + " does not exist (" +
                        std::to_string(data.size()) + " samples)");
    const int64_t s = c.image_size, gap = 4;
    const int64_t cols = std::max<int64_t>(1, o.columns), rows = (static_cast<int64_t>(picks.size()) + cols - 1) / cols;
    const int64_t cell_w = 3 * s + 2 * gap;
    cv::Mat canvas(static_cast<int>(rows * (s + gap) - gap), static_cast<int>(cols * (cell_w + 3 * gap) - 3 * gap),
                   CV_8UC3, cv::Scalar::all(255));
    model.eval();
    torch::NoGradGuard no_grad;
    for (size_t n = 0; n < picks.size(); ++n) {
        const Sample smp = data.load(picks[n], true);
        const torch::Tensor rgb =
            torch::from_blob(const_cast<uint8_t*>(smp.rgb.data()), {1, s, s, 3}, torch::kUInt8).clone();
        const torch::Tensor coeffs =
            torch::from_blob(const_cast<float*>(smp.coeffs.data()), {1, c.road_coefficients}).clone();
        const torch::Tensor derived = torch::full({1}, smp.derived_labels ? 1.0f : 0.0f);
        const torch::Tensor probs = torch::sigmoid(model.forward(model.normalize(rgb), coeffs, derived)).contiguous();
        const torch::Tensor pred = (probs[0] > o.threshold).to(torch::kUInt8).contiguous();
        const cv::Mat image(static_cast<int>(s), static_cast<int>(s), CV_8UC3, const_cast<uint8_t*>(smp.rgb.data()));
        // Sample labels are HWC (as decoded), the network's output is CHW.
        cv::Mat panels[3] = {image.clone(), overlay(image, smp.lanes.data(), s, 1, 3),
                             overlay(image, pred.data_ptr<uint8_t>(), s, s * s, 1)};
        tint_ignored(panels[1], smp, s);
        const int64_t x0 = static_cast<int64_t>(n) % cols * (cell_w + 3 * gap),
                      y0 = static_cast<int64_t>(n) / cols * (s + gap);
        for (int p = 0; p < 3; ++p)
            panels[p].copyTo(canvas(cv::Rect(static_cast<int>(x0 + p * (s + gap)), static_cast<int>(y0),
                                             static_cast<int>(s), static_cast<int>(s))));
    }
    cv::Mat bgr;
    cv::cvtColor(canvas, bgr, cv::COLOR_RGB2BGR);
    const std::string tmp = o.out_png + ".tmp.png";
    if (!cv::imwrite(tmp, bgr)) throw Error(o.out_png + ": cannot write the picture");
    std::filesystem::rename(tmp, o.out_png);
    return static_cast<int64_t>(picks.size());
}

}  // namespace sio_train
