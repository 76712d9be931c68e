// Joining lanes that continue one another: pieces of one lane boundary from consecutive roads (whose tiles
// overlap past the road ends, so the pieces overlap by up to half a tile) or from fragments within a road.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "host/mapper/mapper.h"

namespace host::mapper {
namespace {

// Unit direction of the polyline's last ~2 m.
Eigen::Vector2d end_direction(const std::vector<Eigen::Vector2d>& l) {
    const Eigen::Vector2d& e = l.back();
    for (size_t i = l.size() - 1; i-- > 0;)
        if ((e - l[i]).norm() >= 2.0 || i == 0) return (e - l[i]).normalized();
    return Eigen::Vector2d::UnitX();
}

// Unit direction of the polyline at arc length s.
Eigen::Vector2d direction_at(const std::vector<Eigen::Vector2d>& l, double s) {
    double arc = 0.0;
    for (size_t i = 1; i < l.size(); ++i) {
        const double seg = (l[i] - l[i - 1]).norm();
        if (arc + seg >= s || i + 1 == l.size()) return (l[i] - l[i - 1]).normalized();
        arc += seg;
    }
    return Eigen::Vector2d::UnitX();
}

struct Join {
    size_t a = 0, b = 0;
    bool reverse_a = false, reverse_b = false;
    double arc_b = 0.0;  // where a's end projects onto b
    double gap_m = std::numeric_limits<double>::infinity();
};

// Can b continue a past a's end? Both as oriented.
std::optional<Join> try_join(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b,
                             const MapperConfig& cfg) {
    double arc = 0.0;
    const double gap = distance_to_polyline(b, a.back(), &arc);
    if (gap > cfg.join_m || arc > polyline_length(b) - 0.5) return std::nullopt;  // b must go on past a's end
    if (distance_to_polyline(a, b.front()) > cfg.join_m) return std::nullopt;   // and start at or before it
    if (end_direction(a).dot(direction_at(b, arc)) < std::cos(cfg.join_angle_rad)) return std::nullopt;
    Join j;
    j.arc_b = arc;
    j.gap_m = gap;
    return j;
}

std::vector<Eigen::Vector2d> reversed(std::vector<Eigen::Vector2d> l) {
    std::reverse(l.begin(), l.end());
    return l;
}

MappedLane concatenate(const MappedLane& a, const MappedLane& b, const std::vector<Eigen::Vector2d>& la,
                       const std::vector<Eigen::Vector2d>& lb, double arc_b) {
    MappedLane out;
    out.points_local = la;
    double arc = 0.0;
    for (size_t i = 0; i < lb.size(); ++i) {
        if (i > 0) arc += (lb[i] - lb[i - 1]).norm();
        if (arc > arc_b + 0.25) out.points_local.push_back(lb[i]);
    }
    const MappedLane& major = a.n_points >= b.n_points ? a : b;
    out.lane_class = major.lane_class;
    const double na = static_cast<double>(a.n_points), nb = static_cast<double>(b.n_points);
    out.confidence = (a.confidence * na + b.confidence * nb) / std::max(1.0, na + nb);
    out.road_id = a.road_id;
    out.road_ids = a.road_ids;
    for (const int64_t r : b.road_ids)
        if (std::find(out.road_ids.begin(), out.road_ids.end(), r) == out.road_ids.end()) out.road_ids.push_back(r);
    out.n_points = a.n_points + b.n_points;
    return out;
}

}  // namespace

std::vector<MappedLane> join_lanes(std::vector<MappedLane> lanes, const MapperConfig& cfg) {
    for (;;) {
        std::optional<Join> best;
        for (size_t i = 0; i < lanes.size(); ++i)
            for (size_t k = 0; k < lanes.size(); ++k) {
                if (i == k) continue;
                for (const bool ra : {false, true})
                    for (const bool rb : {false, true}) {
                        const std::vector<Eigen::Vector2d> la = ra ? reversed(lanes[i].points_local) : lanes[i].points_local;
                        const std::vector<Eigen::Vector2d> lb = rb ? reversed(lanes[k].points_local) : lanes[k].points_local;
                        std::optional<Join> j = try_join(la, lb, cfg);
                        if (j && (!best || j->gap_m < best->gap_m)) {
                            *j = {i, k, ra, rb, j->arc_b, j->gap_m};
                            best = j;
                        }
                    }
            }
        if (!best) break;
        const MappedLane& a = lanes[best->a];
        const MappedLane& b = lanes[best->b];
        const std::vector<Eigen::Vector2d> la = best->reverse_a ? reversed(a.points_local) : a.points_local;
        const std::vector<Eigen::Vector2d> lb = best->reverse_b ? reversed(b.points_local) : b.points_local;
        MappedLane joined = concatenate(a, b, la, lb, best->arc_b);
        const size_t hi = std::max(best->a, best->b), lo = std::min(best->a, best->b);
        lanes.erase(lanes.begin() + static_cast<std::ptrdiff_t>(hi));
        lanes.erase(lanes.begin() + static_cast<std::ptrdiff_t>(lo));
        lanes.push_back(std::move(joined));
    }
    return lanes;
}

}  // namespace host::mapper
