#pragma once
// Hand-made roads and painted lines for the lanelet tests (metres, x east, y north).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "host/hdmap/map.h"
#include "host/lanelet/lanelet.h"

namespace lanelet_test {

using host::hdmap::BoundaryType;
using Line = std::vector<Eigen::Vector2d>;

// Points every step_m from a to b (both included).
inline Line straight(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double step_m = 5.0) {
    Line out;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / step_m)));
    for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
    return out;
}

inline void add_line(host::hdmap::Map& m, Line pts, BoundaryType type, const std::string& road = "") {
    host::hdmap::Boundary b;
    b.source_id = "in" + std::to_string(m.boundaries.size());
    b.road_id = road;
    b.type = type;
    b.points_local = std::move(pts);
    m.boundaries.push_back(std::move(b));
}

// A map at Karlsruhe with no lines yet.
inline host::hdmap::Map empty_map() {
    host::hdmap::Map m;
    m.crs = host::geo::LocalFrame({49.0, 8.4}).crs();
    return m;
}

inline host::lanelet::LaneletRoad road(std::int64_t way, Line centre, std::vector<std::int64_t> nodes,
                                       host::osm::Oneway oneway, int lanes, double width_m = 0.0) {
    host::lanelet::LaneletRoad r;
    r.way_id = way;
    r.centre_local = std::move(centre);
    r.node_ids = std::move(nodes);
    r.oneway = oneway;
    r.lanes = lanes;
    r.width_m = width_m;
    return r;
}

// The mean lateral position (y) and the direction (+1 east, -1 west) of a lane running along x.
struct LaneAlongX {
    double y = 0;
    int dir = 0;
};
inline LaneAlongX along_x(const host::hdmap::Map& m, const host::hdmap::Lane& lane) {
    const auto c = host::lanelet::lane_centerline(m, lane);
    LaneAlongX out;
    for (const auto& p : c) out.y += p.y() / static_cast<double>(c.size());
    out.dir = c.back().x() > c.front().x() ? 1 : -1;
    return out;
}

}  // namespace lanelet_test
