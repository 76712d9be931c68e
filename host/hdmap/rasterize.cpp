#include "host/hdmap/rasterize.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace host::hdmap {
namespace {

// a..b clipped to [x0, x1] x [y0, y1]; false when nothing is left.
bool clip(Eigen::Vector2d& a, Eigen::Vector2d& b, double x0, double y0, double x1, double y1) {
    double t0 = 0.0, t1 = 1.0;
    if (!clip_segment(a, b, {x0, y0}, {x1, y1}, t0, t1)) return false;
    const Eigen::Vector2d a0 = a, d = b - a;
    a = a0 + t0 * d;
    b = a0 + t1 * d;
    return true;
}

constexpr int kShift = 8;  // sub-pixel bits of cv::line: endpoints keep 1/256 px

}  // namespace

SegmentIndex::SegmentIndex(const Map& map, double cell_m) : cell_m_(cell_m > 0.0 ? cell_m : 32.0) {
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        const Boundary& b = map.boundaries[i];
        const auto cls = b.lane_class();
        if (!cls) continue;
        for (std::size_t k = 1; k < b.points_local.size(); ++k) {
            segments_.push_back({b.points_local[k - 1], b.points_local[k], static_cast<int>(i), *cls});
            lo = lo.cwiseMin(b.points_local[k - 1]).cwiseMin(b.points_local[k]);
            hi = hi.cwiseMax(b.points_local[k - 1]).cwiseMax(b.points_local[k]);
        }
    }
    if (segments_.empty()) return;
    origin_local_ = lo;
    // A city map spans a few km: keep the grid below ~1e6 cells whatever cell_m asks for.
    const Eigen::Vector2d extent = hi - lo;
    while ((extent.x() / cell_m_ + 1) * (extent.y() / cell_m_ + 1) > 1e6) cell_m_ *= 2.0;
    nx_ = static_cast<int>(extent.x() / cell_m_) + 1;
    ny_ = static_cast<int>(extent.y() / cell_m_) + 1;
    auto cell_range = [&](const Segment& s, int& cx0, int& cy0, int& cx1, int& cy1) {
        const Eigen::Vector2d a = (s.a_local.cwiseMin(s.b_local) - origin_local_) / cell_m_;
        const Eigen::Vector2d b = (s.a_local.cwiseMax(s.b_local) - origin_local_) / cell_m_;
        cx0 = std::clamp(static_cast<int>(a.x()), 0, nx_ - 1), cy0 = std::clamp(static_cast<int>(a.y()), 0, ny_ - 1);
        cx1 = std::clamp(static_cast<int>(b.x()), 0, nx_ - 1), cy1 = std::clamp(static_cast<int>(b.y()), 0, ny_ - 1);
    };
    // Two passes (count, fill) give a compact CSR layout without per-cell vectors.
    cell_start_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    for (const Segment& s : segments_) {
        int cx0, cy0, cx1, cy1;
        cell_range(s, cx0, cy0, cx1, cy1);
        for (int cy = cy0; cy <= cy1; ++cy)
            for (int cx = cx0; cx <= cx1; ++cx) ++cell_start_[static_cast<std::size_t>(cy) * nx_ + cx + 1];
    }
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    cell_items_.resize(static_cast<std::size_t>(cell_start_.back()));
    std::vector<int> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t i = 0; i < segments_.size(); ++i) {
        int cx0, cy0, cx1, cy1;
        cell_range(segments_[i], cx0, cy0, cx1, cy1);
        for (int cy = cy0; cy <= cy1; ++cy)
            for (int cx = cx0; cx <= cx1; ++cx)
                cell_items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cy) * nx_ + cx]++)] =
                    static_cast<int>(i);
    }
}

std::vector<int> SegmentIndex::query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
    std::vector<int> out;
    if (segments_.empty()) return out;
    const Eigen::Vector2d a = (lo - origin_local_) / cell_m_, b = (hi - origin_local_) / cell_m_;
    if (b.x() < 0 || b.y() < 0 || a.x() >= nx_ || a.y() >= ny_) return out;
    const int cx0 = std::clamp(static_cast<int>(std::floor(a.x())), 0, nx_ - 1);
    const int cy0 = std::clamp(static_cast<int>(std::floor(a.y())), 0, ny_ - 1);
    const int cx1 = std::clamp(static_cast<int>(std::floor(b.x())), 0, nx_ - 1);
    const int cy1 = std::clamp(static_cast<int>(std::floor(b.y())), 0, ny_ - 1);
    for (int cy = cy0; cy <= cy1; ++cy) {
        for (int cx = cx0; cx <= cx1; ++cx) {
            const std::size_t c = static_cast<std::size_t>(cy) * nx_ + cx;
            for (int k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
                const Segment& s = segments_[static_cast<std::size_t>(cell_items_[static_cast<std::size_t>(k)])];
                const Eigen::Vector2d smin = s.a_local.cwiseMin(s.b_local), smax = s.a_local.cwiseMax(s.b_local);
                if (smax.x() >= lo.x() && smin.x() <= hi.x() && smax.y() >= lo.y() && smin.y() <= hi.y())
                    out.push_back(cell_items_[static_cast<std::size_t>(k)]);
            }
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

void tile_bounds_local(const geo::TileGeometry& tile, double margin_px, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
    lo = Eigen::Vector2d(1e300, 1e300);
    hi = -lo;
    for (double u : {-margin_px, tile.width_px + margin_px}) {
        for (double v : {-margin_px, tile.height_px + margin_px}) {
            const Eigen::Vector2d p = tile.pixel_to_local(u, v);
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
}

void draw_segment(cv::Mat& channel, const geo::TileGeometry& tile, const Eigen::Vector2d& a_local,
                  const Eigen::Vector2d& b_local, const RasterOptions& opt) {
    // OpenCV puts integer coordinates at pixel centres; the tile puts pixel centres at +0.5.
    const Eigen::Vector2d half(0.5, 0.5);
    Eigen::Vector2d a = tile.local_to_pixel(a_local) - half;
    Eigen::Vector2d b = tile.local_to_pixel(b_local) - half;
    // Clipping first keeps the fixed-point endpoints in range for far-away segments.
    const double m = opt.line_width_px + 2.0;
    if (!clip(a, b, -m, -m, tile.width_px + m, tile.height_px + m)) return;
    if (opt.line_width_px <= 1 || opt.anti_alias) {
        // The paper's 1 px line: an 8-connected Bresenham line between sub-pixel end points.
        const double scale = 1 << kShift;
        const cv::Point pa(static_cast<int>(std::lround(a.x() * scale)), static_cast<int>(std::lround(a.y() * scale)));
        const cv::Point pb(static_cast<int>(std::lround(b.x() * scale)), static_cast<int>(std::lround(b.y() * scale)));
        cv::line(channel, pa, pb, cv::Scalar(opt.anti_alias ? 255 : 1), std::max(1, opt.line_width_px),
                 opt.anti_alias ? cv::LINE_AA : cv::LINE_8, kShift);
        return;
    }
    // Wider lines: every pixel whose centre is closer than width / 2 to the segment (a capsule). OpenCV's
    // thick lines come out 1-2 px wider than asked; this keeps "width w" exactly w px across the line.
    const double r = 0.5 * opt.line_width_px;
    const int c0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x()) - r)));
    const int c1 = std::min(channel.cols - 1, static_cast<int>(std::ceil(std::max(a.x(), b.x()) + r)));
    const int r0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y()) - r)));
    const int r1 = std::min(channel.rows - 1, static_cast<int>(std::ceil(std::max(a.y(), b.y()) + r)));
    const Eigen::Vector2d d = b - a;
    const double len2 = d.squaredNorm();
    for (int row = r0; row <= r1; ++row) {
        auto* line = channel.ptr<std::uint8_t>(row);
        for (int col = c0; col <= c1; ++col) {
            const Eigen::Vector2d q(col, row);  // pixel centre in OpenCV coordinates
            const double t = len2 > 0.0 ? std::clamp((q - a).dot(d) / len2, 0.0, 1.0) : 0.0;
            if ((q - (a + t * d)).squaredNorm() < r * r) line[col] = 1;
        }
    }
}

cv::Mat rasterize_lanes(const SegmentIndex& index, const geo::TileGeometry& tile, const RasterOptions& opt) {
    std::vector<cv::Mat> channels(kNumLaneClasses);
    for (cv::Mat& c : channels) c = cv::Mat::zeros(tile.height_px, tile.width_px, CV_8UC1);
    Eigen::Vector2d lo, hi;
    tile_bounds_local(tile, opt.line_width_px + 2.0, lo, hi);
    for (int id : index.query(lo, hi)) {
        const SegmentIndex::Segment& s = index.segments()[static_cast<std::size_t>(id)];
        draw_segment(channels[static_cast<std::size_t>(s.cls)], tile, s.a_local, s.b_local, opt);
    }
    cv::Mat out;
    cv::merge(channels, out);
    return out;
}

cv::Mat rasterize_lanes(const Map& map, const geo::TileGeometry& tile, const RasterOptions& opt) {
    return rasterize_lanes(SegmentIndex(map), tile, opt);
}

}  // namespace host::hdmap
