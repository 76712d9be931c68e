// Joining lanes that continue one another: pieces of one lane boundary from consecutive roads (whose tiles
// overlap past the road ends, so the pieces overlap by up to half a tile) or from fragments within a road.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "host/mapper/mapper.h"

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

// Lane ends in square cells of `reach_m`, and per end the lanes with a segment within reach_m of it. A join needs
// one lane's end within join_m of the other lane, so these lists hold every partner a join can have.
class EndNeighbours {
public:
    EndNeighbours(const std::vector<MappedLane>& lanes, double reach_m) : reach_m_(reach_m) {
        points_.reserve(2 * lanes.size());
        for (const MappedLane& l : lanes) {
            const auto& p = l.points_local;
            points_.push_back(p.empty() ? Eigen::Vector2d::Zero() : p.front());
            points_.push_back(p.empty() ? Eigen::Vector2d::Zero() : p.back());
        }
        // The ends sorted by cell, the occupied cells in a hash map of (first, count) into the order. An empty
        // lane has no ends (its place holds two unused slots).
        for (uint32_t e = 0; e < points_.size(); ++e)
            if (!lanes[e / 2].points_local.empty()) order_.push_back(e);
        std::vector<uint64_t> keys(points_.size());
        for (size_t e = 0; e < points_.size(); ++e) keys[e] = key(cell(points_[e].x()), cell(points_[e].y()));
        std::sort(order_.begin(), order_.end(),
                  [&](uint32_t a, uint32_t b) { return std::tie(keys[a], a) < std::tie(keys[b], b); });
        for (size_t i = 0; i < order_.size();) {
            size_t j = i;
            while (j < order_.size() && keys[order_[j]] == keys[order_[i]]) ++j;
            cells_.emplace(keys[order_[i]], std::make_pair(static_cast<uint32_t>(i), static_cast<uint32_t>(j - i)));
            i = j;
        }
        lanes_near_.resize(points_.size());
        for (uint32_t x = 0; x < lanes.size(); ++x) {
            const auto& p = lanes[x].points_local;
            if (p.size() == 1) add_segment(x, p[0], p[0]);
            for (size_t i = 0; i + 1 < p.size(); ++i) add_segment(x, p[i], p[i + 1]);
        }
    }
    // Lists `lane` at every end within reach_m of the segment (once per end for consecutive calls).
    void add_segment(uint32_t lane, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
        const Eigen::Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
        const int64_t x0 = cell(lo.x() - reach_m_), x1 = cell(hi.x() + reach_m_);
        const int64_t y0 = cell(lo.y() - reach_m_), y1 = cell(hi.y() + reach_m_);
        for (int64_t cx = x0; cx <= x1; ++cx)
            for (int64_t cy = y0; cy <= y1; ++cy) {
                const auto it = cells_.find(key(cx, cy));
                if (it == cells_.end()) continue;
                for (uint32_t k = it->second.first; k < it->second.first + it->second.second; ++k) {
                    const uint32_t e = order_[k];
                    double t = 0.0;
                    if (segment_distance2(a, b, points_[e], t) > reach_m_ * reach_m_) continue;
                    std::vector<uint32_t>& list = lanes_near_[e];
                    if (list.empty() || list.back() != lane) list.push_back(lane);
                }
            }
    }
    // End 2 x is lane x's first point, 2 x + 1 its last.
    const std::vector<uint32_t>& lanes_near(uint32_t end) const { return lanes_near_[end]; }

private:
    int64_t cell(double v) const { return static_cast<int64_t>(std::floor(v / reach_m_)); }
    static uint64_t key(int64_t cx, int64_t cy) {
        return (static_cast<uint64_t>(cx) << 32) ^ static_cast<uint64_t>(cy & 0xffffffff);
    }
    double reach_m_;
    std::vector<Eigen::Vector2d> points_;
    std::vector<uint32_t> order_;
    std::unordered_map<uint64_t, std::pair<uint32_t, uint32_t>> cells_;
    std::vector<std::vector<uint32_t>> lanes_near_;
};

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
    // join needs one lane's end within join_m of the other, so a lane's partners are the lanes listed at its
    // two ends (EndNeighbours, with 1 mm of slack; try_join decides exactly, as before).
    //
    // A joined lane's ends are its two parts' outer ends, which are ends of input lanes, so the lists of the
    // input lanes' ends serve every lane ever made: a dead lane listed there forwards to the lane it is part of
    // (through `joined_into`), and the one segment that links a joined lane's parts is added at the ends near
    // it. A segment grid of every lane (what this replaced) held 134 MB of cell entries for a 300 km region's
    // merge (201 MB while it grew): the ends and their lists take a few MB.
    std::vector<uint32_t> joined_into(lanes.size());
    std::vector<std::array<uint32_t, 2>> end_ids(lanes.size());  // a live lane's first and last point's end
    for (uint32_t id = 0; id < lanes.size(); ++id) {
        joined_into[id] = id;
        end_ids[id] = {2 * id, 2 * id + 1};
    }
    EndNeighbours ends(lanes, cfg.join_m + 1e-3);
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
        if (lanes[x].points_local.empty()) return partners;
        for (const uint32_t end : end_ids[x])
            for (const uint32_t near : ends.lanes_near(end))
                if (const uint32_t y = live(near); y != x) partners.push_back(y);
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
            lanes[x].points_local = {};  // dead: free its points (the ends' lists forward it)
        }
        joined_into.push_back(c);
        end_ids.push_back({end_ids[best.a][best.reverse_a ? 1 : 0], end_ids[best.b][best.reverse_b ? 0 : 1]});
        if (link + 1 < joined.points_local.size())
            ends.add_segment(c, joined.points_local[link], joined.points_local[link + 1]);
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
