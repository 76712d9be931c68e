// Joining lanes that continue one another: pieces of one lane boundary from consecutive roads (whose tiles
// overlap past the road ends, so the pieces overlap by up to half a tile) or from fragments within a road.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <tuple>

#include "host/mapper/mapper.h"
#include "host/mapper/spatial_index.h"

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
    if (distance_to_polyline(a, b.front()) > cfg.join_m) return std::nullopt;     // and start at or before it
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

}  // namespace

MappedLane concatenate_lanes(const MappedLane& a, const MappedLane& b, const std::vector<Eigen::Vector2d>& la,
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

std::vector<MappedLane> join_lanes(std::vector<MappedLane> lanes, const MapperConfig& cfg) {
    // The all-pairs rule: repeatedly join the pair with the smallest gap, ties to the first (a, b, reverse_a,
    // reverse_b) in list order, the two erased and the joined lane appended. Here lanes get ids in list order
    // (the joined one the next id), so live ids sort as list positions do; every valid join sits in a queue
    // ordered by (gap, a, b, reverse_a, reverse_b), and joins of dead lanes are dropped when they surface. A
    // join needs each lane's end within join_m of the other, so partners come from a segment grid at the ends.
    struct Oriented {
        std::vector<Eigen::Vector2d> fwd, rev;
    };
    std::vector<Oriented> shape;
    std::vector<uint8_t> alive;
    SegmentGrid grid(cfg.join_m);
    auto add = [&](const MappedLane& l) {
        const uint32_t id = static_cast<uint32_t>(shape.size());
        shape.push_back({l.points_local, reversed(l.points_local)});
        alive.push_back(1);
        grid.add(id, l.points_local);
    };
    for (const MappedLane& l : lanes) add(l);
    auto order = [](const Join& x, const Join& y) {
        return std::tie(x.gap_m, x.a, x.b, x.reverse_a, x.reverse_b) <
               std::tie(y.gap_m, y.a, y.b, y.reverse_a, y.reverse_b);
    };
    std::set<Join, decltype(order)> queue(order);
    auto offer = [&](size_t a, size_t b) {  // every orientation of b continuing a
        for (const bool ra : {false, true})
            for (const bool rb : {false, true}) {
                const std::vector<Eigen::Vector2d>& la = ra ? shape[a].rev : shape[a].fwd;
                const std::vector<Eigen::Vector2d>& lb = rb ? shape[b].rev : shape[b].fwd;
                if (std::optional<Join> j = try_join(la, lb, cfg)) queue.insert({a, b, ra, rb, j->arc_b, j->gap_m});
            }
    };
    std::vector<uint32_t> partners;
    auto partners_of = [&](size_t x) -> const std::vector<uint32_t>& {
        partners.clear();
        if (shape[x].fwd.empty()) return partners;
        for (const Eigen::Vector2d& end : {shape[x].fwd.front(), shape[x].fwd.back()})
            for (const SegmentGrid::Entry& e : grid.near(end))
                if (e.line != x && alive[e.line]) partners.push_back(e.line);
        std::sort(partners.begin(), partners.end());
        partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
        return partners;
    };
    for (size_t x = 0; x < lanes.size(); ++x)
        for (const uint32_t y : partners_of(x)) offer(x, y);  // (y, x) is offered from y's ends
    while (!queue.empty()) {
        const Join best = *queue.begin();
        queue.erase(queue.begin());
        if (!alive[best.a] || !alive[best.b]) continue;
        const MappedLane& a = lanes[best.a];
        const MappedLane& b = lanes[best.b];
        MappedLane joined = concatenate_lanes(a, b, best.reverse_a ? shape[best.a].rev : shape[best.a].fwd,
                                              best.reverse_b ? shape[best.b].rev : shape[best.b].fwd, best.arc_b);
        alive[best.a] = alive[best.b] = 0;
        lanes.push_back(std::move(joined));
        add(lanes.back());
        const size_t c = lanes.size() - 1;
        for (const uint32_t y : partners_of(c)) {
            offer(c, y);
            offer(y, c);
        }
    }
    std::vector<MappedLane> out;
    for (size_t i = 0; i < lanes.size(); ++i)
        if (alive[i]) out.push_back(std::move(lanes[i]));
    return out;
}

}  // namespace host::mapper
