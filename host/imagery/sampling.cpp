#include "host/imagery/sampling.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <limits>
#include <sstream>

namespace host::imagery::detail {
namespace {

// Pixel centres 0.5, 0.5 + step, ... and always the last centre n - 0.5, so the grid spans the image exactly.
std::vector<double> nodes_along(int n_px, int step_px) {
    std::vector<double> u;
    for (double c = 0.5; c < n_px - 0.5; c += step_px) u.push_back(c);
    u.push_back(n_px - 0.5);
    return u;
}

// The cell holding pixel centre c (nodes uniform but the last) and the weight of its second node.
void locate(const std::vector<double>& nodes, int step_px, int index, std::size_t& cell, double& t) {
    if (nodes.size() < 2) {
        cell = 0;
        t = 0.0;
        return;
    }
    cell = std::min(static_cast<std::size_t>(index / step_px), nodes.size() - 2);
    t = (index + 0.5 - nodes[cell]) / (nodes[cell + 1] - nodes[cell]);
}

}  // namespace

SourceCoords SourceCoords::build(int width_px, int height_px, const PixelFn& fn, double tol_px) {
    SourceCoords sc;
    sc.width_px_ = width_px;
    sc.height_px_ = height_px;
    for (int step = kInitialStep_px;; step /= 2) {
        sc.step_px_ = step;
        sc.node_u_ = nodes_along(width_px, step);
        sc.node_v_ = nodes_along(height_px, step);
        const std::size_t nu = sc.node_u_.size(), nv = sc.node_v_.size();
        sc.nodes_.assign(nu * nv, Eigen::Vector2d::Zero());
        sc.all_finite_ = true;
        for (std::size_t j = 0; j < nv; ++j)
            for (std::size_t i = 0; i < nu; ++i) {
                const Eigen::Vector2d s = fn({sc.node_u_[i], sc.node_v_[j]});
                sc.nodes_[j * nu + i] = s;
                sc.all_finite_ = sc.all_finite_ && s.allFinite();
            }
        // Bilinear interpolation at a cell's centre is the mean of its corners; compare with the exact mapping.
        double err = 0.0;
        for (std::size_t j = 0; sc.all_finite_ && j + 1 < nv; ++j)
            for (std::size_t i = 0; i + 1 < nu; ++i) {
                if (sc.node_u_[i + 1] - sc.node_u_[i] <= 1.0 && sc.node_v_[j + 1] - sc.node_v_[j] <= 1.0) continue;
                const Eigen::Vector2d mean = 0.25 * (sc.nodes_[j * nu + i] + sc.nodes_[j * nu + i + 1] +
                                                     sc.nodes_[(j + 1) * nu + i] + sc.nodes_[(j + 1) * nu + i + 1]);
                const Eigen::Vector2d exact =
                    fn({0.5 * (sc.node_u_[i] + sc.node_u_[i + 1]), 0.5 * (sc.node_v_[j] + sc.node_v_[j + 1])});
                err = std::max(err, exact.allFinite() ? (exact - mean).norm() : 0.0);
            }
        sc.measured_error_px_ = err;
        // Non-finite nodes mean part of the grid is outside the source's domain: the read reports it missing,
        // so refining would only cost time.
        if (err <= tol_px || step == 1 || !sc.all_finite_) break;
    }
    sc.min_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    sc.max_ = -sc.min_;
    for (const Eigen::Vector2d& s : sc.nodes_)
        if (s.allFinite()) {
            sc.min_ = sc.min_.cwiseMin(s);
            sc.max_ = sc.max_.cwiseMax(s);
        }
    return sc;
}

Eigen::Vector2d SourceCoords::at(int col, int row) const {
    std::size_t i = 0, j = 0;
    double tu = 0.0, tv = 0.0;
    locate(node_u_, step_px_, col, i, tu);
    locate(node_v_, step_px_, row, j, tv);
    const std::size_t nu = node_u_.size();
    const std::size_t i1 = std::min(i + 1, nu - 1), j1 = std::min(j + 1, node_v_.size() - 1);
    const Eigen::Vector2d top = (1.0 - tu) * nodes_[j * nu + i] + tu * nodes_[j * nu + i1];
    const Eigen::Vector2d bottom = (1.0 - tu) * nodes_[j1 * nu + i] + tu * nodes_[j1 * nu + i1];
    return (1.0 - tv) * top + tv * bottom;
}

double SourceCoords::min_scale() const {
    const int r = height_px_ / 2, c = width_px_ / 2;
    Eigen::Matrix2d jac = Eigen::Matrix2d::Identity();
    if (width_px_ > 1) jac.col(0) = (at(width_px_ - 1, r) - at(0, r)) / (width_px_ - 1);
    if (height_px_ > 1) jac.col(1) = (at(c, height_px_ - 1) - at(c, 0)) / (height_px_ - 1);
    if (!jac.allFinite()) return 1.0;
    if (width_px_ == 1) jac.col(0) = Eigen::Vector2d(jac(1, 1), -jac(0, 1));  // assume square pixels
    if (height_px_ == 1) jac.col(1) = Eigen::Vector2d(-jac(1, 0), jac(0, 0));
    // Closed form for 2 x 2: sigma_min^2 = (F - sqrt(F^2 - 4 det^2)) / 2 with F the squared Frobenius norm.
    const double f = jac.squaredNorm(), det = jac(0, 0) * jac(1, 1) - jac(0, 1) * jac(1, 0);
    return std::sqrt(std::max(0.0, 0.5 * (f - std::sqrt(std::max(0.0, f * f - 4.0 * det * det)))));
}

void SourceCoords::fill_remap(const Eigen::Vector2d& scale, const Eigen::Vector2d& offset, cv::Mat& map_x,
                              cv::Mat& map_y) const {
    map_x.create(height_px_, width_px_, CV_32FC1);
    map_y.create(height_px_, width_px_, CV_32FC1);
    const std::size_t nu = node_u_.size();
    std::vector<std::size_t> cell(width_px_);
    std::vector<double> weight(width_px_);
    for (int c = 0; c < width_px_; ++c) locate(node_u_, step_px_, c, cell[c], weight[c]);
    std::vector<Eigen::Vector2d> row_nodes(nu);
    constexpr float kInvalid = -1e6f;
    for (int r = 0; r < height_px_; ++r) {
        std::size_t j = 0;
        double tv = 0.0;
        locate(node_v_, step_px_, r, j, tv);
        const std::size_t j1 = std::min(j + 1, node_v_.size() - 1);
        for (std::size_t i = 0; i < nu; ++i) row_nodes[i] = (1.0 - tv) * nodes_[j * nu + i] + tv * nodes_[j1 * nu + i];
        float* mx = map_x.ptr<float>(r);
        float* my = map_y.ptr<float>(r);
        for (int c = 0; c < width_px_; ++c) {
            const std::size_t i = cell[c], i1 = std::min(i + 1, nu - 1);
            const Eigen::Vector2d s = (1.0 - weight[c]) * row_nodes[i] + weight[c] * row_nodes[i1];
            if (!s.allFinite()) {
                mx[c] = my[c] = kInvalid;
                continue;
            }
            // Subtract the window offset in double before narrowing: source coordinates of a slippy mosaic reach
            // 1e8 px, where float would lose the sub-pixel part.
            mx[c] = static_cast<float>(s.x() * scale.x() - offset.x() - 0.5);
            my[c] = static_cast<float>(s.y() * scale.y() - offset.y() - 0.5);
        }
    }
}

cv::Rect sample_window(const SourceCoords& coords, const Eigen::Vector2d& scale, const cv::Size& size_px) {
    const Eigen::Vector2d lo = coords.min().cwiseProduct(scale), hi = coords.max().cwiseProduct(scale);
    if (!(lo.x() <= hi.x() && lo.y() <= hi.y())) return {};
    // Indices are s - 0.5; bilinear sampling touches floor(index) and floor(index) + 1, but an index within
    // kSnap of an integer k touches only k: cv::remap rounds the fraction to 1/32, so below 1/64 the neighbour's
    // weight is exactly 0. Without the snap an output grid aligned with the source (a slippy tile written from
    // an aligned mosaic) would need a row of the neighbouring tile for nothing.
    constexpr double kSnap = 1e-3;
    const auto clamp_lo = [](double v, int n) {
        return static_cast<int>(std::clamp(std::floor(v - 0.5 + kSnap), 0.0, double(n)));
    };
    const auto clamp_hi = [](double v, int n) {
        const double index = v - 0.5;
        const double k = std::round(index);
        const double last = std::abs(index - k) < kSnap ? k : std::floor(index) + 1.0;
        return static_cast<int>(std::clamp(last + 1.0, 0.0, double(n)));
    };
    const int x0 = clamp_lo(lo.x(), size_px.width), x1 = clamp_hi(hi.x(), size_px.width);
    const int y0 = clamp_lo(lo.y(), size_px.height), y1 = clamp_hi(hi.y(), size_px.height);
    if (x1 <= x0 || y1 <= y0) return {};
    return {x0, y0, x1 - x0, y1 - y0};
}

int decimation(double rest_factor) {
    // Bounded before the cast: a hostile geotransform gives factors like 7e51, whose cast to int is undefined (found
    // by tests/fuzz, fuzz_geotiff). 2^20 px per output pixel already reads one source pixel per output tile.
    constexpr double kMaxDecimation = 1 << 20;
    return rest_factor >= 2.0 && std::isfinite(rest_factor)
               ? static_cast<int>(std::floor(std::min(rest_factor, kMaxDecimation)))
               : 1;
}

cv::Rect decimation_window(const cv::Rect& window, int decimation, const cv::Size& raster_px) {
    if (decimation <= 1) return window;
    const cv::Rect grown(window.x - decimation, window.y - decimation, window.width + 2 * decimation,
                         window.height + 2 * decimation);
    return grown & cv::Rect(0, 0, raster_px.width, raster_px.height);
}

cv::Size decimated_size(const cv::Size& window, int decimation) {
    return {std::max(1, (window.width + decimation - 1) / decimation),
            std::max(1, (window.height + decimation - 1) / decimation)};
}

int bounded_decimation(const cv::Rect& needed, int decimation, const cv::Size& raster_px, const cv::Size& output_px) {
    const double max_area = std::max(kMaxBuffer_px, 4.0 * double(output_px.width) * output_px.height);
    const auto fits = [&](int d) {
        const cv::Size b = decimated_size(decimation_window(needed, d, raster_px).size(), d);
        return b.width <= kMaxBufferSide_px && b.height <= kMaxBufferSide_px && double(b.width) * b.height <= max_area;
    };
    int d = std::max(1, decimation);
    if (fits(d)) return d;
    // A first guess from the window alone, then up until the grown window fits (a few steps at most: growing
    // by d on each side adds at most 2 buffer pixels a side).
    const double w = needed.width, h = needed.height;
    d = std::max({d, int(std::ceil(w / kMaxBufferSide_px)), int(std::ceil(h / kMaxBufferSide_px)),
                  int(std::ceil(std::sqrt(w * h / max_area)))});
    while (!fits(d)) d += std::max(1, d / 64);
    return d;
}

Sampled sample_bilinear(const cv::Mat& src, const cv::Mat& valid, const cv::Mat& map_x, const cv::Mat& map_y) {
    Sampled out;
    // Bilinear weights in cv::remap are quantized to 1/32 px (INTER_TAB_SIZE): at most 1/64 px of position error.
    cv::remap(src, out.image, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::Mat valid_in;
    if (!valid.empty()) cv::remap(valid, valid_in, map_x, map_y, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    out.valid.create(map_x.size(), CV_8UC1);
    // Centres within half a pixel of the outer pixel centres are inside the raster (BORDER_REPLICATE covers them).
    constexpr float kEps = 1e-3f;
    const float x_hi = static_cast<float>(src.cols) - 0.5f + kEps, y_hi = static_cast<float>(src.rows) - 0.5f + kEps;
    for (int r = 0; r < map_x.rows; ++r) {
        const float* mx = map_x.ptr<float>(r);
        const float* my = map_y.ptr<float>(r);
        const std::uint8_t* v = valid_in.empty() ? nullptr : valid_in.ptr<std::uint8_t>(r);
        std::uint8_t* o = out.valid.ptr<std::uint8_t>(r);
        for (int c = 0; c < map_x.cols; ++c) {
            o[c] = 0;
            if (!(mx[c] >= -0.5f - kEps && mx[c] <= x_hi && my[c] >= -0.5f - kEps && my[c] <= y_hi))
                ++out.outside_px;
            else if (v != nullptr && v[c] == 0)
                ++out.no_data_px;
            else
                o[c] = 255;
        }
    }
    return out;
}

std::string missing_reason(const Sampled& s, const std::string& what) {
    if (s.outside_px == 0 && s.no_data_px == 0) return {};
    const long total = static_cast<long>(s.valid.total());
    std::ostringstream os;
    if (s.outside_px > 0) os << s.outside_px << " of " << total << " output pixels lie outside " << what;
    if (s.no_data_px > 0)
        os << (s.outside_px > 0 ? "; " : "") << s.no_data_px << " of " << total << " output pixels have no data in "
           << what;
    return os.str();
}

ReadResult finish(Sampled s, Coverage coverage, const std::string& what, int level, const std::string& extra_reason) {
    if (s.image.channels() == 1) cv::cvtColor(s.image, s.image, cv::COLOR_GRAY2RGB);
    std::string why = missing_reason(s, what);
    if (why.empty()) return {std::move(s.image), {}, level, {}};
    if (!extra_reason.empty()) why = extra_reason + "; " + why;
    const long missing_px = s.outside_px + s.no_data_px;
    if (coverage == Coverage::kComplete || missing_px == static_cast<long>(s.valid.total()))
        return ReadResult::missing(std::move(why), level);
    s.image.setTo(cv::Scalar::all(0), s.valid == 0);
    return {std::move(s.image), std::move(why), level, std::move(s.valid)};
}

cv::Mat coords_matrix(const SourceCoords& coords, int width_px, int height_px) {
    cv::Mat out(height_px, width_px, CV_64FC2);
    for (int r = 0; r < height_px; ++r)
        for (int c = 0; c < width_px; ++c) {
            const Eigen::Vector2d s = coords.at(c, r);
            out.at<cv::Vec2d>(r, c) = {s.x(), s.y()};
        }
    return out;
}

void check_grid(const OutputGrid& grid) {
    constexpr int kMaxSide_px = 32768;
    if (grid.width_px < 1 || grid.height_px < 1 || grid.width_px > kMaxSide_px || grid.height_px > kMaxSide_px) {
        std::ostringstream os;
        os << "imagery: output grid " << grid.width_px << " x " << grid.height_px << " px is outside 1.."
           << kMaxSide_px;
        throw Error(os.str());
    }
    if (!(grid.gsd_m_per_px > 0.0) || !std::isfinite(grid.gsd_m_per_px))
        throw Error("imagery: output grid GSD must be positive");
    if (!grid.to_wgs84) throw Error("imagery: output grid has no pixel -> WGS84 function");
}

}  // namespace host::imagery::detail
