// The routing check: ground-truth lane pairs joined by a route, and whether the constructed lanes that
// correspond to them are joined too (docs/METRICS.md "Routing").
#include <algorithm>
#include <cmath>
#include <span>
#include <utility>

#include "host/eval/huge_pages.h"
#include "host/eval/lane_graph.h"
#include "host/eval/lane_graph_detail.h"
#include "host/hdmap/map.h"
#include "host/hdmap/reach.h"

namespace host::eval::detail {

namespace {

// Distance sums of coincident lanes differ by rounding only: such a tie goes to the lower lane index.
constexpr double kTieEps = 1e-9;

// splitmix64: a fixed, portable sequence (std distributions differ between standard libraries).
class SplitMix64 {
public:
    explicit SplitMix64(uint64_t seed) : state_(seed) {}
    uint64_t next() {
        uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
        return z ^ (z >> 31);
    }

private:
    uint64_t state_;
};

// The sources taken 64 at a time: the lanes each reaches in one or more successor steps (lanes without geometry
// included: they still carry the route), as a bit per source (hdmap::reach_masks).
template <typename Visit>
void for_each_source_block(const hdmap::LaneDigraph& g, std::span<const int32_t> sources, const Visit& visit) {
    std::vector<uint64_t> masks;
    std::vector<std::vector<int32_t>> seeds;
    for (size_t first = 0; first < sources.size(); first += 64) {
        const size_t count = std::min<size_t>(64, sources.size() - first);
        seeds.assign(count, {});
        for (size_t k = 0; k < count; ++k) seeds[k] = {sources[first + k]};
        hdmap::reach_masks(g, seeds, hdmap::SeedMode::kAfterOneStep, masks);
        visit(first, count, masks);
    }
}

// Every ordered pair (a, b) of ground-truth lanes with geometry, a != b, b reachable from a, in order of (a, b),
// a among at most max_route_sources lanes; when there are more than max_pairs, a uniform sample of max_pairs of
// them (reservoir sampling over that order, so the sample depends only on the graph and the seed).
std::vector<std::pair<int32_t, int32_t>> route_pairs(const LaneNodeGraph& g, const LaneGraphOptions& options,
                                                     int64_t& total) {
    const size_t lanes = g.lane_nodes.size();
    const auto max_pairs = static_cast<uint64_t>(options.max_route_pairs);
    std::vector<std::pair<int32_t, int32_t>> kept;
    SplitMix64 rng(options.route_seed);
    uint64_t seen = 0;
    std::vector<size_t> sources;
    for (size_t a = 0; a < lanes; ++a)
        if (!g.lane_nodes[a].empty()) sources.push_back(a);
    // Pairs from every lane are quadratic in the map (a search over the whole graph per lane): a large map's pairs
    // start at max_route_sources lanes, evenly spaced in lane order.
    sources = hdmap::evenly_spaced_lanes(std::move(sources), options.max_route_sources);
    const std::vector<int32_t> from(sources.begin(), sources.end());
    for_each_source_block(
        hdmap::lane_digraph(g.successors), from, [&](size_t first, size_t count, const std::vector<uint64_t>& reached) {
            for (size_t k = 0; k < count; ++k) {
                const size_t a = sources[first + k];
                const uint64_t bit = uint64_t{1} << k;
                for (size_t b = 0; b < lanes; ++b) {
                    if (!(reached[b] & bit) || b == a || g.lane_nodes[b].empty()) continue;
                    const std::pair<int32_t, int32_t> p{static_cast<int32_t>(a), static_cast<int32_t>(b)};
                    if (seen < max_pairs) {
                        kept.push_back(p);
                    } else {
                        const uint64_t j = rng.next() % (seen + 1);
                        if (j < max_pairs) kept[static_cast<size_t>(j)] = p;
                    }
                    ++seen;
                }
            }
        });
    total = static_cast<int64_t>(seen);
    std::sort(kept.begin(), kept.end());
    return kept;
}

// A constructed lane's credit from the nodes of one ground-truth lane.
struct Credit {
    int32_t lane;
    int64_t nodes;        // ground-truth nodes with a same-way node of this lane within the radius
    double distance_sum;  // their distances to the nearest such node
    double index_sum;     // that node's index along the lane
};

// A node's place on one lane that lists it, and the lane's direction there.
struct OnLane {
    int32_t lane;
    int32_t index;
    Eigen::Vector2d direction;
};

// Every node's places on the lanes that list it: one for most nodes, several for a joint. Flat (CSR): a vector
// per node cost a 300 km map's scoring 0.5 s of allocations per call.
struct Places {
    std::vector<int32_t> begin;  // node v's places are on[begin[v] .. begin[v + 1])
    std::vector<OnLane> on;
    std::span<const OnLane> of(size_t v) const {
        return {on.data() + begin[v], static_cast<size_t>(begin[v + 1] - begin[v])};
    }
};

Places places(const LaneNodeGraph& g) {
    Places out;
    out.begin.assign(g.points_local.size() + 1, 0);
    for (const std::vector<int32_t>& nodes : g.lane_nodes)
        for (const int32_t v : nodes) ++out.begin[static_cast<size_t>(v) + 1];
    for (size_t v = 0; v < g.points_local.size(); ++v) out.begin[v + 1] += out.begin[v];
    out.on.resize(static_cast<size_t>(out.begin.back()));
    std::vector<int32_t> fill(out.begin.begin(), out.begin.end() - 1);
    for (size_t l = 0; l < g.lane_nodes.size(); ++l) {
        const std::vector<int32_t>& nodes = g.lane_nodes[l];
        for (size_t i = 0; i < nodes.size(); ++i) {
            const size_t next = std::min(i + 1, nodes.size() - 1), prev = i > 0 ? i - 1 : 0;
            const Eigen::Vector2d dir =
                g.points_local[static_cast<size_t>(nodes[next])] - g.points_local[static_cast<size_t>(nodes[prev])];
            out.on[static_cast<size_t>(fill[static_cast<size_t>(nodes[i])]++)] = {static_cast<int32_t>(l),
                                                                                  static_cast<int32_t>(i), dir};
        }
    }
    return out;
}

// Within 90 degrees; a single-node lane has no direction and agrees with any.
bool same_way(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.dot(b) > 0.0 || a.isZero() || b.isZero(); }

// A ground-truth node's candidate: a constructed node within the radius.
struct Near {
    int32_t node;
    double distance2_m2;
};

// Credits every constructed lane that has a node running the same way as `dir` among the candidates of one
// ground-truth node (nearest first: the first node seen on a lane is its nearest).
void credit(const Eigen::Vector2d& dir, std::span<const Near> candidates, const Places& on_lanes,
            std::vector<Credit>& credits, std::vector<int32_t>& seen) {
    seen.clear();
    for (const Near& p : candidates)
        for (const OnLane& on : on_lanes.of(static_cast<size_t>(p.node))) {
            if (!same_way(dir, on.direction) || std::find(seen.begin(), seen.end(), on.lane) != seen.end()) continue;
            seen.push_back(on.lane);
            auto it = std::find_if(credits.begin(), credits.end(), [&](const Credit& c) { return c.lane == on.lane; });
            if (it == credits.end()) it = credits.insert(credits.end(), Credit{on.lane, 0, 0.0, 0.0});
            ++it->nodes;
            it->distance_sum += std::sqrt(p.distance2_m2);
            it->index_sum += on.index;
        }
}

// Most nodes, then the smaller distance sum, then the lower index.
const Credit* best_credit(const std::vector<Credit>& credits) {
    const Credit* best = nullptr;
    for (const Credit& c : credits) {
        if (best &&
            (c.nodes < best->nodes || (c.nodes == best->nodes && c.distance_sum > best->distance_sum - kTieEps &&
                                       (c.distance_sum > best->distance_sum + kTieEps || c.lane > best->lane))))
            continue;
        best = &c;
    }
    return best;
}

}  // namespace

std::vector<LaneCorrespondence> corresponding_lanes(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth,
                                                    const GeoTopo& geo, double min_coverage, bool swapped) {
    const Places on_c = places(constructed), on_g = places(ground_truth);
    const size_t n_g = ground_truth.points_local.size();
    // The candidates of each ground-truth node, nearest first (geo.pairs is sorted by distance).
    const auto gt_of = [swapped](const NodePair& p) { return static_cast<size_t>(swapped ? p.a : p.b); };
    std::vector<int32_t> begin;
    assign_on_huge_pages(begin, n_g + 1, 0);
    std::vector<Near> by_gt;
    assign_on_huge_pages(by_gt, geo.pairs.size(), Near{});
    for (const NodePair& p : geo.pairs) ++begin[gt_of(p) + 1];
    for (size_t v = 0; v < n_g; ++v) begin[v + 1] += begin[v];
    std::vector<int32_t> fill(begin.begin(), begin.end() - 1);
    for (const NodePair& p : geo.pairs)
        by_gt[static_cast<size_t>(fill[gt_of(p)]++)] = {swapped ? p.b : p.a, p.distance2_m2};

    std::vector<LaneCorrespondence> out(ground_truth.lane_nodes.size());
    std::vector<Credit> credits;
    std::vector<int32_t> seen;
    for (size_t l = 0; l < ground_truth.lane_nodes.size(); ++l) {
        const std::vector<int32_t>& nodes = ground_truth.lane_nodes[l];
        // A joint node belongs to every lane meeting there: it only speaks for a lane that has no node of its
        // own (a lane shorter than ~1.5 steps).
        const bool has_own = std::any_of(nodes.begin(), nodes.end(),
                                         [&](int32_t v) { return on_g.of(static_cast<size_t>(v)).size() == 1; });
        credits.clear();
        int64_t voters = 0, covered = 0;
        for (const int32_t node : nodes) {
            const auto v = static_cast<size_t>(node);
            const std::span<const OnLane> on = on_g.of(v);
            if (has_own && on.size() != 1) continue;
            const auto here =
                std::find_if(on.begin(), on.end(), [&](const OnLane& p) { return p.lane == static_cast<int32_t>(l); });
            const std::span<const Near> near(by_gt.data() + begin[v], by_gt.data() + begin[v + 1]);
            credit(here->direction, near, on_c, credits, seen);
            ++voters;
            if (!seen.empty()) ++covered;
        }
        // A lane touched only at its ends (a missing turn between two lanes that are there) has no counterpart.
        if (static_cast<double>(covered) < min_coverage * static_cast<double>(voters)) continue;
        if (const Credit* best = best_credit(credits))
            out[l] = {best->lane, best->index_sum / static_cast<double>(best->nodes)};
    }
    return out;
}

RoutingMetrics routing(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth, const GeoTopo& geo,
                       const LaneGraphOptions& options, bool swapped) {
    RoutingMetrics r;
    const std::vector<LaneCorrespondence> corr =
        corresponding_lanes(constructed, ground_truth, geo, options.route_min_coverage, swapped);
    for (size_t l = 0; l < ground_truth.lane_nodes.size(); ++l) {
        if (ground_truth.lane_nodes[l].empty()) continue;
        ++r.ground_truth_lanes;
        if (corr[l].lane >= 0) ++r.mapped_lanes;
    }
    const std::vector<std::pair<int32_t, int32_t>> pairs = route_pairs(ground_truth, options, r.ground_truth_pairs);
    r.checked_pairs = static_cast<int64_t>(pairs.size());
    // Constructed reachability from each distinct source lane of the mapped pairs, 64 sources a pass.
    std::vector<int32_t> from;
    for (const auto& [a, b] : pairs) {
        const LaneCorrespondence ca = corr[static_cast<size_t>(a)], cb = corr[static_cast<size_t>(b)];
        if (ca.lane >= 0 && cb.lane >= 0) from.push_back(ca.lane);
    }
    std::sort(from.begin(), from.end());
    from.erase(std::unique(from.begin(), from.end()), from.end());
    const size_t n_c = constructed.lane_nodes.size();
    std::vector<uint64_t> reach_from((from.size() + 63) / 64 * n_c);  // block-major: [block][lane]
    for_each_source_block(hdmap::lane_digraph(constructed.successors), from,
                          [&](size_t first, size_t, const std::vector<uint64_t>& reached) {
                              std::copy(reached.begin(), reached.end(), reach_from.begin() + (first / 64) * n_c);
                          });
    for (const auto& [a, b] : pairs) {
        const LaneCorrespondence ca = corr[static_cast<size_t>(a)], cb = corr[static_cast<size_t>(b)];
        if (ca.lane < 0 || cb.lane < 0) continue;
        ++r.mapped_pairs;
        // One constructed lane holding both: the route runs along it when a's part comes first.
        bool connected = ca.lane == cb.lane && ca.position <= cb.position;
        if (!connected) {
            const auto k = static_cast<size_t>(std::lower_bound(from.begin(), from.end(), ca.lane) - from.begin());
            connected = (reach_from[(k / 64) * n_c + static_cast<size_t>(cb.lane)] >> (k % 64)) & 1;
        }
        if (connected) ++r.connected_pairs;
    }
    return r;
}

}  // namespace host::eval::detail
