// Bridging the gaps of one painted line: a car, a tree's shadow or a worn stretch breaks the lane images, and the
// line comes out in pieces end to end with a gap between them, which join_lanes (it needs the pieces to meet)
// leaves apart. Two ends face each other across a gap when the gap is short, the pieces point at each other and
// each one's extension passes close to the other's end; closest pairs first, each end used once, no cycles.
#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <unordered_map>

#include "host/mapper/mapper.h"
#include "host/mapper/union_find.h"

namespace host::mapper {
namespace {

// An end of a lane: its point and the unit direction pointing out of the lane there.
struct End {
    uint32_t lane = 0;
    bool tail = false;  // the last point (else the first)
    Eigen::Vector2d p, out;
};

// Unit direction from the point ~2 m inside the line to its end.
Eigen::Vector2d outward(const std::vector<Eigen::Vector2d>& l, bool tail) {
    const size_t n = l.size();
    const Eigen::Vector2d& e = tail ? l[n - 1] : l[0];
    for (size_t k = 1; k < n; ++k) {
        const Eigen::Vector2d& q = tail ? l[n - 1 - k] : l[k];
        if ((e - q).norm() >= 2.0 || k + 1 == n) return (e - q).normalized();
    }
    return Eigen::Vector2d::UnitX();
}

struct Bridge {
    double cost = 0.0;
    uint32_t a = 0, b = 0;  // indices into the ends
};

// The cost of bridging ends x and y, or a negative value when they do not face each other.
double bridge_cost(const End& x, const End& y, const MapperConfig& cfg) {
    const Eigen::Vector2d g = y.p - x.p;
    const double gap = g.norm();
    if (gap > cfg.bridge_m || x.out.dot(-y.out) < std::cos(cfg.bridge_angle_rad)) return -1.0;
    const auto lateral = [&](const Eigen::Vector2d& dir, const Eigen::Vector2d& v) {
        return std::abs(dir.x() * v.y() - dir.y() * v.x());
    };
    const double limit = cfg.bridge_lateral_m + 0.05 * gap;
    if (gap > 1e-9 && (g.dot(x.out) <= 0.0 || lateral(x.out, g) > limit || lateral(y.out, g) > limit)) return -1.0;
    return gap + lateral(x.out, g) + lateral(y.out, g);
}

}  // namespace

std::vector<MappedLane> bridge_gaps(std::vector<MappedLane> lanes, const MapperConfig& cfg,
                                    const BridgeFilter& allow_bridge) {
    if (cfg.bridge_m <= 0.0) return lanes;
    std::vector<End> ends;
    for (uint32_t i = 0; i < lanes.size(); ++i) {
        const auto& l = lanes[i].points_local;
        if (l.size() < 2 || polyline_length(l) < 1e-6) continue;
        ends.push_back({i, false, l.front(), outward(l, false)});
        ends.push_back({i, true, l.back(), outward(l, true)});
    }
    // Ends hashed in cells of bridge_m: a partner lies in the 3 x 3 cells around.
    const auto cell = [&](const Eigen::Vector2d& p) {
        return std::make_pair(static_cast<int64_t>(std::floor(p.x() / cfg.bridge_m)),
                              static_cast<int64_t>(std::floor(p.y() / cfg.bridge_m)));
    };
    const auto key = [](int64_t cx, int64_t cy) {
        return (static_cast<uint64_t>(cx) << 32) ^ static_cast<uint64_t>(cy & 0xffffffff);
    };
    std::unordered_map<uint64_t, std::vector<uint32_t>> grid;
    for (uint32_t e = 0; e < ends.size(); ++e) {
        const auto [cx, cy] = cell(ends[e].p);
        grid[key(cx, cy)].push_back(e);
    }
    std::vector<Bridge> bridges;
    for (uint32_t e = 0; e < ends.size(); ++e) {
        const auto [cx, cy] = cell(ends[e].p);
        for (int64_t dx = -1; dx <= 1; ++dx)
            for (int64_t dy = -1; dy <= 1; ++dy) {
                const auto it = grid.find(key(cx + dx, cy + dy));
                if (it == grid.end()) continue;
                for (const uint32_t f : it->second) {
                    if (f <= e || ends[f].lane == ends[e].lane) continue;
                    if (lanes[ends[f].lane].lane_class != lanes[ends[e].lane].lane_class)
                        continue;  // a class change is two lines
                    const double c = bridge_cost(ends[e], ends[f], cfg);
                    if (c < 0.0) continue;
                    if (allow_bridge && !allow_bridge(ends[e].p, ends[f].p, lanes[ends[e].lane], lanes[ends[f].lane]))
                        continue;
                    bridges.push_back({c, e, f});
                }
            }
    }
    std::sort(bridges.begin(), bridges.end(),
              [](const Bridge& x, const Bridge& y) { return std::tie(x.cost, x.a, x.b) < std::tie(y.cost, y.a, y.b); });
    // Closest first; each end once; a bridge that would close a loop of pieces is skipped.
    std::vector<int64_t> partner(ends.size(), -1);
    UnionFind uf(lanes.size());
    for (const Bridge& b : bridges) {
        if (partner[b.a] >= 0 || partner[b.b] >= 0) continue;
        if (!uf.unite(ends[b.a].lane, ends[b.b].lane)) continue;
        partner[b.a] = b.b;
        partner[b.b] = b.a;
    }
    // Each lane's two end indices, then the chains walked from a lane whose one end is free.
    std::vector<std::array<int64_t, 2>> end_of(lanes.size(), {-1, -1});
    for (uint32_t e = 0; e < ends.size(); ++e) end_of[ends[e].lane][ends[e].tail ? 1 : 0] = e;
    std::vector<uint8_t> used(lanes.size(), 0);
    std::vector<MappedLane> out;
    for (uint32_t start = 0; start < lanes.size(); ++start) {
        if (used[start]) continue;
        const auto [head, tail] = end_of[start];
        if (head >= 0 && partner[static_cast<size_t>(head)] >= 0 && tail >= 0 &&
            partner[static_cast<size_t>(tail)] >= 0)
            continue;  // inside a chain
        // Walk: leave `start` by the end that has a partner (its tail when it is the chain's head, else reversed).
        const bool reversed = head >= 0 && partner[static_cast<size_t>(head)] >= 0;
        MappedLane chain = lanes[start];
        if (reversed) std::reverse(chain.points_local.begin(), chain.points_local.end());
        used[start] = 1;
        int64_t leave = reversed ? head : tail;
        double confidence_sum = chain.confidence * static_cast<double>(std::max<size_t>(1, chain.n_points));
        size_t weight = std::max<size_t>(1, chain.n_points);
        while (leave >= 0 && partner[static_cast<size_t>(leave)] >= 0) {
            const End& enter = ends[static_cast<size_t>(partner[static_cast<size_t>(leave)])];
            const MappedLane& next = lanes[enter.lane];
            used[enter.lane] = 1;
            if (enter.tail)
                chain.points_local.insert(chain.points_local.end(), next.points_local.rbegin(),
                                          next.points_local.rend());
            else
                chain.points_local.insert(chain.points_local.end(), next.points_local.begin(), next.points_local.end());
            for (const int64_t r : next.road_ids)
                if (std::find(chain.road_ids.begin(), chain.road_ids.end(), r) == chain.road_ids.end())
                    chain.road_ids.push_back(r);
            chain.n_points += next.n_points;
            confidence_sum += next.confidence * static_cast<double>(std::max<size_t>(1, next.n_points));
            weight += std::max<size_t>(1, next.n_points);
            leave = end_of[enter.lane][enter.tail ? 0 : 1];
        }
        chain.confidence = confidence_sum / static_cast<double>(weight);
        out.push_back(std::move(chain));
    }
    return out;
}

}  // namespace host::mapper
