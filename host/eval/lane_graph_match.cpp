// GEO and TOPO: node pairs within the radius, the greedy one-to-one matching, shortest-path balls
// (docs/METRICS.md "GEO" and "TOPO").
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <queue>
#include <string>
#include <thread>
#include <tuple>
#include <utility>

#include "host/eval/cell_columns.h"
#include "host/eval/error.h"
#include "host/eval/huge_pages.h"
#include "host/eval/lane_graph.h"
#include "host/eval/lane_graph_detail.h"

namespace host::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

int64_t cell_of(double v_m, double cell_m) { return static_cast<int64_t>(std::floor(v_m / cell_m)); }

// Below this many TOPO seeds per thread a thread costs more than it saves (when the count is the machine's).
constexpr size_t kSeedsPerThread = 2000;

size_t topo_threads(int requested, size_t seeds) {
    if (requested > 0) return std::max<size_t>(1, std::min(static_cast<size_t>(requested), seeds));
    const size_t machine = std::min<size_t>(8, std::max(1u, std::thread::hardware_concurrency()));
    return std::max<size_t>(1, std::min(machine, seeds / kSeedsPerThread));
}

bool pair_order(const NodePair& x, const NodePair& y) {
    return std::tie(x.distance2_m2, x.a, x.b) < std::tie(y.distance2_m2, y.a, y.b);
}

// The pairs in pair_order: an in-place bucket pass on the distance's bits (the IEEE bits of a non-negative double
// order as the double does, and a shift keeps that order) into buckets of ~32 k pairs, then a sort of each bucket
// inside the caches. One std::sort of a 300 km map's 28 M pairs (450 MB) missed the caches at every level of its
// recursion. Few buckets (at most 4096), so the pass writes at as many places, each in the caches.
void sort_pairs(std::vector<NodePair>& pairs) {
    constexpr size_t kPerBucket = size_t{1} << 15, kMaxBuckets = 4096;
    if (pairs.size() < 2 * kPerBucket) {
        std::sort(pairs.begin(), pairs.end(), pair_order);
        return;
    }
    const auto bits = [](const NodePair& p) { return std::bit_cast<uint64_t>(p.distance2_m2 + 0.0); };  // -0 -> +0
    uint64_t lo = bits(pairs.front()), hi = lo;
    for (const NodePair& p : pairs) lo = std::min(lo, bits(p)), hi = std::max(hi, bits(p));
    const int want = std::bit_width(std::min(kMaxBuckets, pairs.size() / kPerBucket)) - 1;  // log2 of the buckets
    const int shift = std::max(0, static_cast<int>(std::bit_width(hi - lo)) - want);
    const auto bucket = [&](const NodePair& p) { return static_cast<size_t>((bits(p) - lo) >> shift); };
    const size_t buckets = static_cast<size_t>((hi - lo) >> shift) + 1;
    std::vector<size_t> next(buckets + 1, 0);
    for (const NodePair& p : pairs) ++next[bucket(p) + 1];
    for (size_t k = 1; k <= buckets; ++k) next[k] += next[k - 1];
    const std::vector<size_t> end(next.begin() + 1, next.end());
    // Each element is swapped straight into its bucket (American flag sort): no second copy of the pairs.
    for (size_t k = 0; k < buckets; ++k)
        while (next[k] < end[k]) {
            const size_t t = bucket(pairs[next[k]]);
            if (t == k)
                ++next[k];
            else
                std::swap(pairs[next[k]], pairs[next[t]++]);
        }
    for (size_t k = 0, from = 0; k < buckets; from = end[k], ++k)
        std::sort(pairs.begin() + static_cast<std::ptrdiff_t>(from),
                  pairs.begin() + static_cast<std::ptrdiff_t>(end[k]), pair_order);
}

double ratio(int64_t num, int64_t den) { return den > 0 ? static_cast<double>(num) / static_cast<double>(den) : kNaN; }

// The sub-graph comparison of one TOPO seed: the greedy matching restricted to two node sets. The candidate
// pairs are the global ones (their ranks in the global order), so no spatial query is repeated per seed.
// Instead of sorting every candidate of the seed, each constructed node offers its best (lowest-rank) pair whose
// ground-truth node is in the set and free; taking the lowest offer first is the global greedy order, and a node
// whose offer went to another moves on to its next pair. A seed's cost is its candidates, not their sort.
class SubgraphMatcher {
public:
    SubgraphMatcher(std::span<const NodePair> pairs, size_t constructed_nodes, size_t ground_truth_nodes)
        : in_gt_(ground_truth_nodes, -1), used_g_(ground_truth_nodes, -1) {
        auto csr = std::make_shared<Csr>();
        detail::assign_on_huge_pages(csr->begin, constructed_nodes + 1, 0);
        for (const NodePair& p : pairs) ++csr->begin[static_cast<size_t>(p.a) + 1];
        for (size_t v = 0; v < constructed_nodes; ++v) csr->begin[v + 1] += csr->begin[v];
        detail::assign_on_huge_pages(csr->candidates, pairs.size(), Candidate{});
        std::vector<int32_t> fill(csr->begin.begin(), csr->begin.end() - 1);
        // Filled in rank order, so each node's candidates are sorted by rank.
        for (size_t r = 0; r < pairs.size(); ++r)
            csr->candidates[static_cast<size_t>(fill[static_cast<size_t>(pairs[r].a)]++)] = {static_cast<int32_t>(r),
                                                                                             pairs[r].b};
        csr_ = std::move(csr);
    }

    // How many pairs the greedy matching takes between the two sets; `stamp` must differ between calls.
    int64_t matched(const std::vector<int32_t>& constructed, const std::vector<int32_t>& ground_truth, int32_t stamp) {
        for (const int32_t g : ground_truth) in_gt_[static_cast<size_t>(g)] = stamp;
        offers_.clear();
        later_.clear();
        for (const int32_t c : constructed) {
            const int32_t k = next_free(csr_->begin[static_cast<size_t>(c)], c, stamp);
            if (k >= 0) offers_.push_back({csr_->candidates[static_cast<size_t>(k)].rank, k, c});
        }
        // The first offers sorted once and read in order; only the offers made again (a node whose pair went to
        // another) go into a heap, and each step takes the lower of the two heads: the same order as one heap of
        // every offer, without sifting ~700 offers at every step (half the matching's time before).
        sort_by_rank();
        int64_t m = 0;
        for (size_t next = 0; next < offers_.size() || !later_.empty();) {
            Offer o;
            if (later_.empty() || (next < offers_.size() && offers_[next].rank < later_.front().rank)) {
                o = offers_[next++];
            } else {
                std::pop_heap(later_.begin(), later_.end(), later);
                o = later_.back();
                later_.pop_back();
            }
            int32_t& g_used = used_g_[static_cast<size_t>(csr_->candidates[static_cast<size_t>(o.k)].b)];
            if (g_used != stamp) {
                g_used = stamp;
                ++m;
                continue;
            }
            const int32_t k = next_free(o.k + 1, o.c, stamp);
            if (k < 0) continue;
            later_.push_back({csr_->candidates[static_cast<size_t>(k)].rank, k, o.c});
            std::push_heap(later_.begin(), later_.end(), later);
        }
        return m;
    }

private:
    struct Candidate {
        int32_t rank, b;
    };
    struct Offer {
        int32_t rank, k, c;
    };
    static bool later(const Offer& x, const Offer& y) { return x.rank > y.rank; }

    // offers_ by rank (ranks are distinct): a byte of the rank a pass (least significant first), as many passes as
    // the largest rank has bytes; a comparison sort of the ~700 first offers was a third of the matching.
    void sort_by_rank() {
        if (offers_.size() < 64) {
            std::sort(offers_.begin(), offers_.end(), [](const Offer& x, const Offer& y) { return x.rank < y.rank; });
            return;
        }
        int32_t max_rank = 0;
        for (const Offer& o : offers_) max_rank = std::max(max_rank, o.rank);
        spare_.resize(offers_.size());
        for (int shift = 0; shift < 32 && (max_rank >> shift) > 0; shift += 8) {
            std::array<uint32_t, 257> at{};
            for (const Offer& o : offers_) ++at[((static_cast<uint32_t>(o.rank) >> shift) & 0xffu) + 1];
            for (size_t d = 1; d < at.size(); ++d) at[d] += at[d - 1];
            for (const Offer& o : offers_) spare_[at[(static_cast<uint32_t>(o.rank) >> shift) & 0xffu]++] = o;
            offers_.swap(spare_);
        }
    }

    // The first candidate of c from index k on whose ground-truth node is in the set and not yet taken; -1: none.
    int32_t next_free(int32_t k, int32_t c, int32_t stamp) const {
        for (const int32_t end = csr_->begin[static_cast<size_t>(c) + 1]; k < end; ++k) {
            const auto b = static_cast<size_t>(csr_->candidates[static_cast<size_t>(k)].b);
            if (in_gt_[b] == stamp && used_g_[b] != stamp) return k;
        }
        return -1;
    }

    struct Csr {
        std::vector<int32_t> begin;  // over constructed nodes: their candidate pairs, by rank
        std::vector<Candidate> candidates;
    };
    std::shared_ptr<const Csr> csr_;
    std::vector<int32_t> in_gt_, used_g_;  // stamps of the current seed
    std::vector<Offer> offers_;            // the first offer of each node, sorted by rank
    std::vector<Offer> later_;             // offers made again: a min-heap on rank
    std::vector<Offer> spare_;             // sort_by_rank's other buffer
};

}  // namespace

std::vector<NodePair> node_pairs_within(std::span<const Eigen::Vector2d> a, std::span<const Eigen::Vector2d> b,
                                        double radius_m) {
    if (!std::isfinite(radius_m) || radius_m <= 0.0) throw Error("host::eval::node_pairs_within: radius_m must be > 0");
    struct Keyed {
        int64_t cx, cy;
        int32_t index;
    };
    const auto key = [](const Keyed& k) { return std::tie(k.cx, k.cy, k.index); };
    std::vector<Keyed> grid;
    grid.reserve(b.size());
    for (size_t j = 0; j < b.size(); ++j) {
        if (!std::isfinite(b[j].x()) || !std::isfinite(b[j].y()))
            throw Error("host::eval::node_pairs_within: point " + std::to_string(j) + " of b is not finite");
        grid.push_back({cell_of(b[j].x(), radius_m), cell_of(b[j].y(), radius_m), static_cast<int32_t>(j)});
    }
    std::sort(grid.begin(), grid.end(), [&](const Keyed& x, const Keyed& y) { return key(x) < key(y); });
    const detail::CellColumns columns(grid, [](const Keyed& k) { return k.cx; });
    const double r2 = radius_m * radius_m;
    std::vector<NodePair> out;
    for (size_t i = 0; i < a.size(); ++i) {
        if (!std::isfinite(a[i].x()) || !std::isfinite(a[i].y()))
            throw Error("host::eval::node_pairs_within: point " + std::to_string(i) + " of a is not finite");
        // Cells are radius_m wide, so every point closer than the radius is in the 3 x 3 neighbourhood.
        const int64_t cx = cell_of(a[i].x(), radius_m), cy = cell_of(a[i].y(), radius_m);
        for (int64_t x = cx - 1; x <= cx + 1; ++x) {
            const auto [first, last] = columns.column(x, grid.size());
            const auto begin = grid.begin() + static_cast<std::ptrdiff_t>(first);
            const auto end = grid.begin() + static_cast<std::ptrdiff_t>(last);
            for (int64_t y = cy - 1; y <= cy + 1; ++y) {
                const Keyed lo{x, y, std::numeric_limits<int32_t>::min()};
                auto it =
                    std::lower_bound(begin, end, lo, [&](const Keyed& u, const Keyed& v) { return key(u) < key(v); });
                for (; it != end && it->cx == x && it->cy == y; ++it) {
                    const double d2 = (a[i] - b[static_cast<size_t>(it->index)]).squaredNorm();
                    if (d2 < r2) detail::push_back_on_huge_pages(out, NodePair{static_cast<int32_t>(i), it->index, d2});
                }
            }
        }
    }
    sort_pairs(out);
    return out;
}

std::vector<NodePair> greedy_match(std::span<const NodePair> sorted_pairs, size_t size_a, size_t size_b) {
    std::vector<bool> used_a(size_a, false), used_b(size_b, false);
    std::vector<NodePair> out;
    for (const NodePair& p : sorted_pairs) {
        const auto a = static_cast<size_t>(p.a), b = static_cast<size_t>(p.b);
        if (a >= size_a || b >= size_b) throw Error("host::eval::greedy_match: a pair refers to a missing node");
        if (used_a[a] || used_b[b]) continue;
        used_a[a] = used_b[b] = true;
        out.push_back(p);
    }
    return out;
}

namespace detail {

PathBall::PathBall(const LaneNodeGraph& graph, bool directed) : dist_m_(graph.points_local.size(), kInf) {
    auto adj = std::make_shared<Adjacency>();
    adj->begin.assign(graph.points_local.size() + 1, 0);
    for (const LaneNodeGraph::Edge& e : graph.edges) {
        ++adj->begin[static_cast<size_t>(e.from) + 1];
        if (!directed) ++adj->begin[static_cast<size_t>(e.to) + 1];
    }
    for (size_t v = 0; v + 1 < adj->begin.size(); ++v) adj->begin[v + 1] += adj->begin[v];
    adj->to.resize(static_cast<size_t>(adj->begin.back()));
    adj->length_m.resize(adj->to.size());
    std::vector<int32_t> fill(adj->begin.begin(), adj->begin.end() - 1);
    const auto add = [&](int32_t from, int32_t to, double length_m) {
        const auto k = static_cast<size_t>(fill[static_cast<size_t>(from)]++);
        adj->to[k] = to;
        adj->length_m[k] = length_m;
    };
    for (const LaneNodeGraph::Edge& e : graph.edges) {
        add(e.from, e.to, e.length_m);
        if (!directed) add(e.to, e.from, e.length_m);
    }
    adj_ = std::move(adj);
}

const std::vector<int32_t>& PathBall::within(int32_t seed, double budget_m) {
    for (const int32_t v : touched_) dist_m_[static_cast<size_t>(v)] = kInf;
    touched_.clear();
    // Path lengths are sums of node steps: a node exactly at the budget (on paper) must not fall out by rounding.
    const double limit_m = budget_m * (1.0 + 1e-12) + 1e-9;
    const Adjacency& adj = *adj_;
    // Dijkstra with the chains walked, not queued: a lane's nodes have one way on (a node with two neighbours,
    // one of them where the path came from), so a path entering a chain runs along it node by node, adding each
    // step to the distance as the queue would, until it ends, turns worse than a distance already found, or
    // reaches a node where the lanes branch; only such nodes go into the queue. Every distance is the same sum
    // in the same order (d + step, one node at a time), so the ball is the one a queue of every node gives
    // (tests/host/eval/lane_graph_test.cpp `PathBallEqualsPlainDijkstra`); the queue holds a few junction nodes
    // instead of the ~700 nodes of a 50 m ball.
    using Item = std::pair<double, int32_t>;
    heap_.clear();
    const auto improve = [&](int32_t u, double du) {
        const double old = dist_m_[static_cast<size_t>(u)];
        if (du > limit_m || du >= old) return false;
        if (old == kInf) touched_.push_back(u);
        dist_m_[static_cast<size_t>(u)] = du;
        return true;
    };
    const auto walk = [&](int32_t from, int32_t k, double d) {
        int32_t prev = from, x = adj.to[static_cast<size_t>(k)];
        double dx = d + adj.length_m[static_cast<size_t>(k)];
        while (improve(x, dx)) {
            // x's ways on, other than back to prev: one -> go on along the chain; none -> a dead end; more -> queue.
            int32_t next_k = -1, ways = 0;
            for (int32_t e = adj.begin[static_cast<size_t>(x)]; e < adj.begin[static_cast<size_t>(x) + 1]; ++e)
                if (adj.to[static_cast<size_t>(e)] != prev) ++ways, next_k = e;
            if (ways != 1) {
                if (ways > 1) {
                    heap_.push_back({dx, x});
                    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
                }
                return;
            }
            prev = x;
            x = adj.to[static_cast<size_t>(next_k)];
            dx = dx + adj.length_m[static_cast<size_t>(next_k)];
        }
    };
    dist_m_[static_cast<size_t>(seed)] = 0.0;
    touched_.push_back(seed);
    heap_.push_back({0.0, seed});
    while (!heap_.empty()) {
        std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
        const Item top = heap_.back();
        heap_.pop_back();
        if (top.first > dist_m_[static_cast<size_t>(top.second)]) continue;  // a stale entry
        for (int32_t k = adj.begin[static_cast<size_t>(top.second)]; k < adj.begin[static_cast<size_t>(top.second) + 1];
             ++k)
            walk(top.second, k, top.first);
    }
    return touched_;
}

GeoTopo geo_topo(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth, const LaneGraphOptions& options) {
    GeoTopo out;
    LaneGraphMetrics& m = out.metrics;
    out.pairs = node_pairs_within(constructed.points_local, ground_truth.points_local, options.match_radius_m);
    const std::vector<NodePair>& pairs = out.pairs;
    out.matches = greedy_match(pairs, constructed.points_local.size(), ground_truth.points_local.size());
    m.constructed_nodes = static_cast<int64_t>(constructed.points_local.size());
    m.ground_truth_nodes = static_cast<int64_t>(ground_truth.points_local.size());
    m.matched_nodes = static_cast<int64_t>(out.matches.size());
    m.geo = {ratio(m.matched_nodes, m.constructed_nodes), ratio(m.matched_nodes, m.ground_truth_nodes)};

    // The seeds run on several threads, each with its own balls and stamps; the sums are taken in seed order, so
    // the figures do not depend on the thread count.
    const auto stride = static_cast<size_t>(options.topo_seed_stride);
    const size_t seeds = (out.matches.size() + stride - 1) / stride;
    std::vector<double> seed_p(seeds), seed_r(seeds);
    const SubgraphMatcher sub(pairs, constructed.points_local.size(), ground_truth.points_local.size());
    const PathBall ball_c(constructed, options.topo_directed), ball_g(ground_truth, options.topo_directed);
    // Seeds are taken in the order of their constructed node (lane by lane), not in matching order (by distance,
    // scattered over the map): consecutive seeds then share most of their sub-graphs in the caches.
    std::vector<uint32_t> order(seeds);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) {
        return std::pair(out.matches[x * stride].a, x) < std::pair(out.matches[y * stride].a, y);
    });
    const size_t threads = topo_threads(options.threads, seeds);
    const auto run = [&](size_t t) {
        SubgraphMatcher my_sub = sub;
        PathBall my_c = ball_c, my_g = ball_g;
        for (size_t i = t * seeds / threads; i < (t + 1) * seeds / threads; ++i) {
            const size_t s = order[i];
            const NodePair& seed = out.matches[s * stride];
            const std::vector<int32_t>& cs = my_c.within(seed.a, options.topo_budget_m);
            const std::vector<int32_t>& gs = my_g.within(seed.b, options.topo_budget_m);
            const auto matched = static_cast<double>(my_sub.matched(cs, gs, static_cast<int32_t>(s)));
            seed_p[s] = matched / static_cast<double>(cs.size());  // never empty: the seed is in it
            seed_r[s] = matched / static_cast<double>(gs.size());
        }
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t) pool.emplace_back(run, t);
    run(0);
    for (std::thread& th : pool) th.join();
    double sum_p = 0.0, sum_r = 0.0;
    for (size_t s = 0; s < seeds; ++s) sum_p += seed_p[s], sum_r += seed_r[s];
    m.topo_seeds = static_cast<int64_t>(seeds);
    if (m.topo_seeds == 0) {
        // No match at all: TOPO is as bad as GEO (0, or undefined where a map has no node).
        m.topo_mean = {kNaN, kNaN};
        m.topo = m.geo;
        return out;
    }
    const auto n = static_cast<double>(m.topo_seeds);
    m.topo_mean = {sum_p / n, sum_r / n};
    m.topo = {m.geo.precision * m.topo_mean.precision, m.geo.recall * m.topo_mean.recall};
    return out;
}

}  // namespace detail

std::vector<int32_t> nodes_within_path(const LaneNodeGraph& graph, int32_t seed, double budget_m, bool directed) {
    if (seed < 0 || static_cast<size_t>(seed) >= graph.points_local.size())
        throw Error("host::eval::nodes_within_path: seed " + std::to_string(seed) + " is not a node");
    detail::PathBall ball(graph, directed);
    std::vector<int32_t> out = ball.within(seed, budget_m);
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace host::eval
