#include "tools/train/augment.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace sio_train {
namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

uint64_t splitmix(uint64_t x) {
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

cv::Mat wrap(std::vector<uint8_t>& v, int64_t size) {
    return cv::Mat(static_cast<int>(size), static_cast<int>(size), CV_8UC3, v.data());
}

// Zoom about the tile centre ((size - 1) / 2 in pixel-centre coordinates, where x = y = 0).
void zoom(Sample& s, double factor, double label_threshold) {
    const double c = (static_cast<double>(s.size) - 1.0) / 2.0;
    const cv::Matx23d m(factor, 0, (1 - factor) * c, 0, factor, (1 - factor) * c);
    const cv::Size sz(static_cast<int>(s.size), static_cast<int>(s.size));
    cv::Mat rgb = wrap(s.rgb, s.size), out;
    cv::Mat masked;
    cv::inRange(rgb, cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), masked);
    cv::warpAffine(rgb, out, m, sz, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
    cv::warpAffine(masked, masked, m, sz, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar(255));
    out.setTo(cv::Scalar(0, 0, 0), masked);
    out.copyTo(rgb);
    if (!s.lanes.empty()) {
        cv::Mat lanes = wrap(s.lanes, s.size), f, warped;
        lanes.convertTo(f, CV_32FC3);
        cv::warpAffine(f, warped, m, sz, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0));
        cv::Mat bin;
        cv::threshold(warped, bin, label_threshold, 1.0, cv::THRESH_BINARY);
        bin.convertTo(lanes, CV_8UC3);
    }
    if (!s.ignore.empty()) {
        // Any overlap with an ignored pixel stays ignored (bilinear > 0).
        cv::Mat ignore(static_cast<int>(s.size), static_cast<int>(s.size), CV_8UC(s.ignore_channels), s.ignore.data()),
            warped;
        cv::warpAffine(ignore * 255, warped, m, sz, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
        cv::threshold(warped, ignore, 0, 1, cv::THRESH_BINARY);
    }
    zoom_coeffs(s.coeffs.data(), factor);
}

void colour(Sample& s, const AugmentOptions& o, std::mt19937_64& rng) {
    const double brightness = uniform(rng, 1 - o.brightness, 1 + o.brightness);
    const double contrast = uniform(rng, 1 - o.contrast, 1 + o.contrast);
    const double saturation = uniform(rng, 1 - o.saturation, 1 + o.saturation);
    const size_t px = s.rgb.size() / 3;
    double sum = 0;
    size_t road = 0;
    for (size_t i = 0; i < px; ++i) {
        const uint8_t* p = &s.rgb[3 * i];
        if (p[0] | p[1] | p[2]) {
            sum += 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
            ++road;
        }
    }
    const double mean = road ? sum / static_cast<double>(road) : 0.0;
    for (size_t i = 0; i < px; ++i) {
        uint8_t* p = &s.rgb[3 * i];
        if (!(p[0] | p[1] | p[2])) continue;
        const double gray = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
        for (int k = 0; k < 3; ++k) {
            double v = gray + (p[k] - gray) * saturation;
            v = ((v - mean) * contrast + mean) * brightness;
            // Keep road pixels off (0, 0, 0), which means "masked".
            p[k] = static_cast<uint8_t>(std::clamp(std::lround(v), k == 0 ? 1L : 0L, 255L));
        }
    }
}

void blur(Sample& s, double sigma) {
    cv::Mat rgb = wrap(s.rgb, s.size), masked, out;
    cv::inRange(rgb, cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), masked);
    cv::GaussianBlur(rgb, out, cv::Size(0, 0), sigma);
    out.setTo(cv::Scalar(0, 0, 0), masked);
    out.copyTo(rgb);
}

}  // namespace

std::mt19937_64 sample_rng(uint64_t seed, int64_t epoch, int64_t index) {
    return std::mt19937_64(splitmix(splitmix(seed) ^ splitmix(static_cast<uint64_t>(epoch) * 0x100000001B3ull) ^
                                    static_cast<uint64_t>(index)));
}

void flip_coeffs_horizontal(float* c) { c[1] = -c[1]; }
void flip_coeffs_vertical(float* c) {
    for (int k = 0; k < 3; ++k) c[k] = -c[k];
}
void zoom_coeffs(float* c, double s) {
    c[0] = static_cast<float>(c[0] * s);
    c[2] = static_cast<float>(c[2] / s);
}

void augment(Sample& s, const AugmentOptions& o, std::mt19937_64& rng) {
    const bool quadratic = s.coeffs.size() == 3;
    // Draw every random number whether or not its transform applies, so that options do not shift the
    // stream of the ones that follow.
    const bool hflip = uniform(rng, 0, 1) < 0.5, vflip = uniform(rng, 0, 1) < 0.5;
    const bool do_zoom = uniform(rng, 0, 1) < o.scale_prob;
    const double log_range = std::log1p(o.scale_jitter);
    const double factor = std::exp(uniform(rng, -log_range, log_range));
    const bool do_blur = uniform(rng, 0, 1) < o.blur_prob;
    const double sigma = uniform(rng, 0.3, std::max(0.3, o.blur_sigma_max));
    if (quadratic && o.flips && (hflip || vflip)) {
        const int code = hflip && vflip ? -1 : hflip ? 1 : 0;
        cv::Mat rgb = wrap(s.rgb, s.size);
        cv::flip(rgb.clone(), rgb, code);
        if (!s.lanes.empty()) {
            cv::Mat lanes = wrap(s.lanes, s.size);
            cv::flip(lanes.clone(), lanes, code);
        }
        if (!s.ignore.empty()) {
            cv::Mat ignore(static_cast<int>(s.size), static_cast<int>(s.size), CV_8UC(s.ignore_channels),
                           s.ignore.data());
            cv::flip(ignore.clone(), ignore, code);
        }
        if (hflip) flip_coeffs_horizontal(s.coeffs.data());
        if (vflip) flip_coeffs_vertical(s.coeffs.data());
    }
    if (quadratic && do_zoom && o.scale_jitter > 0) zoom(s, factor, o.label_threshold);
    if (o.brightness > 0 || o.contrast > 0 || o.saturation > 0) colour(s, o, rng);
    if (do_blur && o.blur_sigma_max > 0) blur(s, sigma);
}

}  // namespace sio_train
