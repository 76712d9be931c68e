#include "host/tiling/road_network.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace host::tiling {

std::map<std::string, double> default_class_widths_m() {
    // Typical carriageway widths (both directions) of roads without width or lane tags. A motorway is mapped
    // as one way per carriageway, so its entry is one carriageway of 2 lanes plus a hard shoulder.
    return {{"motorway", 10.0},      {"trunk", 8.0},         {"primary", 7.5},     {"secondary", 7.0},
            {"tertiary", 6.5},       {"unclassified", 5.5},  {"residential", 5.5}, {"living_street", 4.5},
            {"service", 3.5},        {"motorway_link", 5.0}, {"trunk_link", 5.0},  {"primary_link", 4.5},
            {"secondary_link", 4.5}, {"tertiary_link", 4.5}};
}

double road_width_m(const osm::Road& road, const RoadWidthConfig& config) {
    if (road.width_m) return *road.width_m;
    if (road.lanes) return *road.lanes * config.lane_width_m;
    if (road.lanes_forward || road.lanes_backward) {
        return (road.lanes_forward.value_or(0) + road.lanes_backward.value_or(0)) * config.lane_width_m;
    }
    const auto it = config.class_width_m.find(road.highway);
    return it != config.class_width_m.end() ? it->second : config.unknown_class_width_m;
}

Eigen::Vector2d LocalRoad::point_at(double s_m) const {
    if (points_local.empty()) return Eigen::Vector2d::Zero();
    double s = std::clamp(s_m, 0.0, length_m);
    for (std::size_t i = 1; i < points_local.size(); ++i) {
        const Eigen::Vector2d d = points_local[i] - points_local[i - 1];
        const double len = d.norm();
        if (s <= len || i + 1 == points_local.size()) {
            return points_local[i - 1] + (len > 0.0 ? std::min(s / len, 1.0) : 0.0) * d;
        }
        s -= len;
    }
    return points_local.back();
}

void sample_road(LocalRoad& road, double spacing_m) {
    if (!(spacing_m > 0.0)) {
        std::ostringstream os;
        os << "road sampling: spacing must be > 0 m, got " << spacing_m;
        throw Error(os.str());
    }
    auto& pts = road.points_local;
    pts.erase(std::unique(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return (a - b).norm() < 1e-9; }),
              pts.end());
    road.samples_local.clear();
    road.samples_s_m.clear();
    road.length_m = 0.0;
    if (pts.empty()) return;
    for (std::size_t i = 1; i < pts.size(); ++i) road.length_m += (pts[i] - pts[i - 1]).norm();

    // Walk the polyline once; s_next is the arc length of the next sample.
    road.samples_local.push_back(pts[0]);
    road.samples_s_m.push_back(0.0);
    std::size_t k = 1;
    double seg_start_s = 0.0;
    for (std::size_t i = 1; i < pts.size(); ++i) {
        const Eigen::Vector2d d = pts[i] - pts[i - 1];
        const double len = d.norm();
        // Multiplying k * spacing (not accumulating) keeps the samples free of drift on long roads.
        for (double s = k * spacing_m; s <= seg_start_s + len; s = (++k) * spacing_m) {
            road.samples_local.push_back(pts[i - 1] + ((s - seg_start_s) / len) * d);
            road.samples_s_m.push_back(s);
        }
        seg_start_s += len;
    }
    if (road.length_m - road.samples_s_m.back() > 1e-3) {
        road.samples_local.push_back(pts.back());
        road.samples_s_m.push_back(road.length_m);
    }
}

SegmentIndex::SegmentIndex(const std::vector<LocalRoad>& roads, double cell_m, double pad_m) : cell_m_(cell_m) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
    for (const LocalRoad& r : roads) {
        for (const auto& p : r.points_local) {
            lo = lo.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
    }
    if (lo.x() > hi.x()) return;
    lo.array() -= pad_m;
    hi.array() += pad_m;
    origin_cell_ = (lo / cell_m_).array().floor().cast<int>();
    const Eigen::Vector2i last = (hi / cell_m_).array().floor().cast<int>();
    cols_ = last.x() - origin_cell_.x() + 1;
    rows_ = last.y() - origin_cell_.y() + 1;

    // Two passes (count, then fill) give a compact CSR array instead of one vector per cell.
    auto for_each_cell = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, auto&& fn) {
        const Eigen::Vector2d smin = a.cwiseMin(b).array() - pad_m, smax = a.cwiseMax(b).array() + pad_m;
        const Eigen::Vector2i c0 = (smin / cell_m_).array().floor().cast<int>() - origin_cell_.array();
        const Eigen::Vector2i c1 = (smax / cell_m_).array().floor().cast<int>() - origin_cell_.array();
        for (int cy = c0.y(); cy <= c1.y(); ++cy) {
            for (int cx = c0.x(); cx <= c1.x(); ++cx) fn(static_cast<std::size_t>(cy) * cols_ + cx);
        }
    };
    std::vector<std::uint32_t> count(static_cast<std::size_t>(cols_) * rows_ + 1, 0);
    for (const LocalRoad& r : roads) {
        for (std::size_t i = 0; i + 1 < r.points_local.size(); ++i) {
            for_each_cell(r.points_local[i], r.points_local[i + 1], [&](std::size_t c) { ++count[c + 1]; });
        }
    }
    for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
    cell_start_ = count;
    refs_.resize(count.back());
    for (std::uint32_t ri = 0; ri < roads.size(); ++ri) {
        const auto& pts = roads[ri].points_local;
        for (std::uint32_t i = 0; i + 1 < pts.size(); ++i) {
            for_each_cell(pts[i], pts[i + 1], [&](std::size_t c) { refs_[count[c]++] = {ri, i}; });
        }
    }
}

std::vector<SegmentIndex::SegmentRef> SegmentIndex::query(const Eigen::Vector2d& min_local,
                                                          const Eigen::Vector2d& max_local) const {
    std::vector<SegmentRef> out;
    if (cols_ == 0) return out;
    const Eigen::Vector2i c0 =
        ((min_local / cell_m_).array().floor().cast<int>() - origin_cell_.array()).max(0).matrix();
    const Eigen::Vector2i c1 = ((max_local / cell_m_).array().floor().cast<int>() - origin_cell_.array())
                                   .min(Eigen::Array2i(cols_ - 1, rows_ - 1))
                                   .matrix();
    for (int cy = c0.y(); cy <= c1.y(); ++cy) {
        for (int cx = c0.x(); cx <= c1.x(); ++cx) {
            const std::size_t c = static_cast<std::size_t>(cy) * cols_ + cx;
            out.insert(out.end(), refs_.begin() + cell_start_[c], refs_.begin() + cell_start_[c + 1]);
        }
    }
    std::sort(out.begin(), out.end(), [](const SegmentRef& a, const SegmentRef& b) {
        return a.road != b.road ? a.road < b.road : a.segment < b.segment;
    });
    out.erase(std::unique(
                  out.begin(), out.end(),
                  [](const SegmentRef& a, const SegmentRef& b) { return a.road == b.road && a.segment == b.segment; }),
              out.end());
    return out;
}

RoadNetwork make_road_network(std::vector<LocalRoad> roads, const geo::LocalFrame& frame, double sample_spacing_m,
                              double max_margin_m) {
    double widest_m = 0.0;
    for (LocalRoad& r : roads) {
        sample_road(r, sample_spacing_m);
        widest_m = std::max(widest_m, r.width_m);
    }
    // 32 m cells: a 64 m tile's box (up to 91 m when rotated) touches at most 4 x 4 cells.
    SegmentIndex index(roads, 32.0, 0.5 * widest_m + max_margin_m);
    return RoadNetwork{frame, std::move(roads), std::move(index)};
}

RoadNetwork make_road_network(const std::vector<osm::Road>& roads, const geo::LocalFrame& frame,
                              const NetworkConfig& config, double max_margin_m) {
    std::vector<LocalRoad> local;
    local.reserve(roads.size());
    for (const osm::Road& r : roads) {
        LocalRoad lr;
        lr.way_id = r.way_id;
        lr.width_m = road_width_m(r, config.widths);
        lr.points_local.reserve(r.geometry.size());
        for (const auto& p : r.geometry) lr.points_local.push_back(frame.to_local(p));
        local.push_back(std::move(lr));
    }
    return make_road_network(std::move(local), frame, config.sample_spacing_m, max_margin_m);
}

}  // namespace host::tiling
