// Joining lanes that continue one another: pieces of one lane boundary from consecutive roads (whose tiles
// overlap past the road ends, so the pieces overlap by up to half a tile) or from fragments within a road.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <tuple>

#include "host/mapper/mapper.h"
#include "host/mapper/spatial_index.h"

namespace host::mapper {
namespace {

// Unit direction of the polyline's last ~2 m.
Eigen::Vector2d end_direction(const PolylineView& l) {
    const Eigen::Vector2d& e = l.back();
    for (size_t i = l.size() - 1; i-- > 0;)
        if ((e - l[i]).norm() >= 2.0 || i == 0) return (e - l[i]).normalized();
    return Eigen::Vector2d::UnitX();
}

// Unit direction of the polyline at arc length s.
Eigen::Vector2d direction_at(const PolylineView& l, double s) {
    double arc = 0.0;
    for (size_t i = 1; i < l.size(); ++i) {
        const double seg = (l[i] - l[i - 1]).norm();
        if (arc + seg >= s || i + 1 == l.size()) return (l[i] - l[i - 1]).normalized();
        arc += seg;
    }
    return Eigen::Vector2d::UnitX();
}

struct Join {
    double arc_b = 0.0;  // where a's end projects onto b
    double gap_m = std::numeric_limits<double>::infinity();
};

// Can b continue a past a's end? Both as oriented.
std::optional<Join> try_join(const PolylineView& a, const PolylineView& b, const MapperConfig& cfg) {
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

MappedLane concatenate(const MappedLane& a, const MappedLane& b, const PolylineView& la, const PolylineView& lb,
                       double arc_b) {
    MappedLane out;
    out.points_local = la.copy();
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

MappedLane concatenate_lanes(const MappedLane& a, const MappedLane& b, const std::vector<Eigen::Vector2d>& la,
                             const std::vector<Eigen::Vector2d>& lb, double arc_b) {
    return concatenate(a, b, PolylineView{la}, PolylineView{lb}, arc_b);
}

std::vector<MappedLane> join_lanes(std::vector<MappedLane> lanes, const MapperConfig& cfg) {
    // The all-pairs rule: repeatedly join the pair with the smallest gap, ties to the first (a, b, reverse_a,
    // reverse_b) in list order, the two erased and the joined lane appended. Here lanes get ids in list order
    // (the joined one the next id), so live ids sort as list positions do; every valid join sits in a queue
    // ordered by (gap, a, b, reverse_a, reverse_b), and joins of dead lanes are dropped when they surface. A
    // join needs each lane's end within join_m of the other, so partners come from a segment grid at the ends.
    //
    // A joined lane is not added to the grid again: its segments are its two parts' (the part of b it keeps
    // is a sub-line of b) plus the one segment that links them, so the parts' entries forward to it (through
    // `joined_into`) and only that link is added. Re-adding every joined lane, and keeping the dead ones,
    // grew memory and time with the square of a chain's length: a 300 km region's merge held 0.8 GB for it.
    // The candidates stay a superset of the lanes within join_m; try_join decides exactly, as before.
    std::vector<uint32_t> joined_into;  // a dead lane's successor; a live lane points at itself
    SegmentGrid grid(cfg.join_m);
    for (const MappedLane& l : lanes) {
        const uint32_t id = static_cast<uint32_t>(joined_into.size());
        joined_into.push_back(id);
        grid.add_line_cells(id, l.points_local);
    }
    auto live = [&](uint32_t x) {  // the live lane that x is part of, with path halving
        while (joined_into[x] != x) x = joined_into[x] = joined_into[joined_into[x]];
        return x;
    };
    // The queue holds every valid join offered so far, in (gap, a, b, reverse_a, reverse_b) order. Most of it is
    // offered before the first join (the pieces' own partners: 550 k offers for a 300 km region's merge) and most
    // of it goes stale (a lane joined elsewhere): a binary heap over all of it missed the caches on every level
    // of every pop (56 MB at 300 km). So the first offers are sorted once and read in order, the later ones
    // (joined lanes') go to a heap, and each pop takes the smaller head of the two: the same total order. An
    // offer keeps its key only; a join's arc on b is found again when it is made (the lanes are unchanged while
    // both live).
    struct Offer {
        double gap_m;
        uint32_t a, b;
        bool reverse_a, reverse_b;
    };
    auto before = [](const Offer& x, const Offer& y) {
        return std::tie(x.gap_m, x.a, x.b, x.reverse_a, x.reverse_b) <
               std::tie(y.gap_m, y.a, y.b, y.reverse_a, y.reverse_b);
    };
    auto later = [&](const Offer& x, const Offer& y) { return before(y, x); };
    std::vector<Offer> first_offers, queue;
    bool started = false;
    auto line = [&](uint32_t x, bool reverse) { return PolylineView{lanes[x].points_local, reverse}; };
    auto offer = [&](uint32_t a, uint32_t b) {  // every orientation of b continuing a
        for (const bool ra : {false, true})
            for (const bool rb : {false, true}) {
                if (const std::optional<Join> j = try_join(line(a, ra), line(b, rb), cfg)) {
                    if (!started) {
                        first_offers.push_back({j->gap_m, a, b, ra, rb});
                    } else {
                        queue.push_back({j->gap_m, a, b, ra, rb});
                        std::push_heap(queue.begin(), queue.end(), later);
                    }
                }
            }
    };
    std::vector<uint32_t> partners;
    auto partners_of = [&](size_t x) -> const std::vector<uint32_t>& {
        partners.clear();
        const std::vector<Eigen::Vector2d>& l = lanes[x].points_local;
        if (l.empty()) return partners;
        for (const Eigen::Vector2d& end : {l.front(), l.back()})
            for (const SegmentGrid::Entry& e : grid.near(end))
                if (const uint32_t y = live(e.line); y != x) partners.push_back(y);
        std::sort(partners.begin(), partners.end());
        partners.erase(std::unique(partners.begin(), partners.end()), partners.end());
        return partners;
    };
    const size_t first = lanes.size();
    for (size_t x = 0; x < first; ++x)
        for (const uint32_t y : partners_of(x)) offer(static_cast<uint32_t>(x), y);  // (y, x): from y's ends
    std::sort(first_offers.begin(), first_offers.end(), before);
    started = true;
    size_t next_first = 0;
    while (next_first < first_offers.size() || !queue.empty()) {
        Offer best;
        if (!queue.empty() && (next_first == first_offers.size() || before(queue.front(), first_offers[next_first]))) {
            std::pop_heap(queue.begin(), queue.end(), later);
            best = queue.back();
            queue.pop_back();
        } else {
            best = first_offers[next_first++];
        }
        if (joined_into[best.a] != best.a || joined_into[best.b] != best.b) continue;
        const PolylineView la = line(best.a, best.reverse_a), lb = line(best.b, best.reverse_b);
        const double arc_b = try_join(la, lb, cfg)->arc_b;
        MappedLane joined = concatenate(lanes[best.a], lanes[best.b], la, lb, arc_b);
        const uint32_t c = static_cast<uint32_t>(lanes.size());
        const size_t link = la.size() - 1;  // joined's segment from a's last vertex to b's first kept one
        for (const uint32_t x : {best.a, best.b}) {
            joined_into[x] = c;
            lanes[x].points_local = {};  // dead: free its points (the forwarded grid entries stay)
        }
        joined_into.push_back(c);
        if (link + 1 < joined.points_local.size())
            grid.add_line_cells(c, std::span(joined.points_local).subspan(link, 2));
        lanes.push_back(std::move(joined));
        for (const uint32_t y : partners_of(c)) {
            offer(c, y);
            offer(y, c);
        }
    }
    std::vector<MappedLane> out;
    for (size_t i = 0; i < lanes.size(); ++i)
        if (joined_into[i] == i) out.push_back(std::move(lanes[i]));
    return out;
}

}  // namespace host::mapper
