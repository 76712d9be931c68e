// GEO / TOPO / routing on small hand-made lane graphs whose figures are worked out in docs/METRICS.md
// "Lane-graph metrics", and the pieces (densification, mid-lines, pair grid, path balls) against brute force.
#include "host/eval/lane_graph.h"

#include <gtest/gtest.h>

#include <queue>
#include <random>

#include "host/eval/error.h"
#include "host/eval/lane_graph_detail.h"
#include "host/eval/report.h"

using namespace host::eval;
using host::hdmap::Lane;
using host::hdmap::Map;

namespace {

Lane lane(std::vector<Eigen::Vector2d> centerline, std::vector<int> successors = {}) {
    Lane l;
    l.centerline_local = std::move(centerline);
    l.successors = std::move(successors);
    return l;
}

// The worked example: lane 0 (0,0)->(10,0), then lane 1 straight on to (20,0) and lane 2 turning left to
// (10,10). At 1 m steps: 11 + 10 + 10 = 31 nodes (lane 0's end is the others' start).
Map tee() {
    Map m;
    m.lanes = {lane({{0, 0}, {10, 0}}, {1, 2}), lane({{10, 0}, {20, 0}}), lane({{10, 0}, {10, 10}})};
    return m;
}

// Small enough to count by hand: nodes every 1 m, radius 0.5 m, sub-graphs of 2 m, every match a seed.
LaneGraphOptions hand() {
    LaneGraphOptions o;
    o.node_step_m = 1.0;
    o.match_radius_m = 0.5;
    o.topo_budget_m = 2.0;
    o.topo_seed_stride = 1;
    return o;
}

void expect_perfect(const LaneGraphMetrics& m) {
    EXPECT_DOUBLE_EQ(m.geo.precision, 1.0);
    EXPECT_DOUBLE_EQ(m.geo.recall, 1.0);
    EXPECT_DOUBLE_EQ(m.geo.f1(), 1.0);
    EXPECT_DOUBLE_EQ(m.topo.precision, 1.0);
    EXPECT_DOUBLE_EQ(m.topo.recall, 1.0);
    EXPECT_DOUBLE_EQ(m.topo.f1(), 1.0);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 1.0);
}

}  // namespace

TEST(LaneGraph, OptionsFromThePixelsOfTheReference) {
    const LaneGraphOptions d;
    const LaneGraphOptions at_aerial = LaneGraphOptions::from_pixels(0.125);
    EXPECT_DOUBLE_EQ(at_aerial.node_step_m, d.node_step_m);
    EXPECT_DOUBLE_EQ(at_aerial.match_radius_m, d.match_radius_m);
    EXPECT_DOUBLE_EQ(at_aerial.topo_budget_m, d.topo_budget_m);
    const LaneGraphOptions ulg = LaneGraphOptions::from_pixels(0.15);
    EXPECT_NEAR(ulg.node_step_m, 0.30, 1e-12);
    EXPECT_NEAR(ulg.match_radius_m, 1.20, 1e-12);
    EXPECT_NEAR(ulg.topo_budget_m, 60.0, 1e-12);
    LaneGraphOptions bad;
    bad.match_radius_m = 0.0;
    EXPECT_THROW(validate(bad), Error);
    bad = {};
    bad.topo_seed_stride = 0;
    EXPECT_THROW(validate(bad), Error);
    bad = {};
    bad.node_step_m = std::nan("");
    EXPECT_THROW(lane_graph_metrics(tee(), tee(), bad), Error);
}

TEST(LaneGraph, DensifiesLanesAndMergesJoints) {
    const LaneNodeGraph g = lane_node_graph(tee(), hand());
    ASSERT_EQ(g.points_local.size(), 31u);
    ASSERT_EQ(g.lane_nodes[0].size(), 11u);
    ASSERT_EQ(g.lane_nodes[1].size(), 11u);
    EXPECT_EQ(g.lane_nodes[1].front(), g.lane_nodes[0].back());
    EXPECT_EQ(g.lane_nodes[2].front(), g.lane_nodes[0].back());
    EXPECT_EQ(g.edges.size(), 30u);  // a tree of 31 nodes
    // 10.4 m at 1 m steps: round(10.4) = 10 pieces of 1.04 m.
    Map one;
    one.lanes = {lane({{0, 0}, {10.4, 0}})};
    const LaneNodeGraph h = lane_node_graph(one, hand());
    ASSERT_EQ(h.points_local.size(), 11u);
    EXPECT_NEAR(h.points_local[1].x(), 1.04, 1e-12);
    // A successor that starts 1 m away is joined by an edge of 1 m, not merged.
    Map gap = tee();
    gap.lanes[1].centerline_local = {{11, 0}, {20, 0}};
    const LaneNodeGraph k = lane_node_graph(gap, hand());
    EXPECT_EQ(k.points_local.size(), 31u);  // 11 + 10 (lane 1: 9 m) + 10
    EXPECT_NE(k.lane_nodes[1].front(), k.lane_nodes[0].back());
}

TEST(LaneGraph, MidLineOfBoundariesRunsWithTheLeftOnItsLeft) {
    const std::vector<Eigen::Vector2d> left{{0, 1}, {10, 1}}, right{{0, -1}, {10, -1}};
    std::vector<Eigen::Vector2d> m = mid_line(left, right);
    ASSERT_GE(m.size(), 2u);
    EXPECT_NEAR((m.front() - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((m.back() - Eigen::Vector2d(10, 0)).norm(), 0.0, 1e-12);
    for (const Eigen::Vector2d& p : m) EXPECT_NEAR(p.y(), 0.0, 1e-12);
    // The right boundary drawn the other way, or both: the same line, still running +x.
    const std::vector<Eigen::Vector2d> right_rev{{10, -1}, {0, -1}}, left_rev{{10, 1}, {0, 1}};
    for (const auto& [l, r] : {std::pair{left, right_rev}, std::pair{left_rev, right_rev}}) {
        m = mid_line(l, r);
        EXPECT_NEAR((m.front() - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
        EXPECT_NEAR((m.back() - Eigen::Vector2d(10, 0)).norm(), 0.0, 1e-12);
    }
    EXPECT_TRUE(mid_line({{0, 1}}, right).empty());

    // Through a Map: a lane without a centre line, its left side in two pieces (the second drawn backwards).
    Map map;
    map.boundaries.resize(3);
    map.boundaries[0].points_local = {{0, 1}, {5, 1}};
    map.boundaries[1].points_local = {{10, 1}, {5, 1}};
    map.boundaries[2].points_local = {{10, -1}, {0, -1}};
    Lane l;
    l.left = {0, 1};
    l.right = {2};
    map.lanes = {l};
    const auto centre = lane_centerlines(map);
    ASSERT_EQ(centre.size(), 1u);
    ASSERT_GE(centre[0].size(), 2u);
    EXPECT_NEAR((centre[0].front() - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((centre[0].back() - Eigen::Vector2d(10, 0)).norm(), 0.0, 1e-12);
}

TEST(LaneGraph, PairGridFindsExactlyThePairsOfBruteForce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coord(-20.0, 20.0);
    // far: one point of each set 10,000 km away, so the grid's columns are too many for a table (the search
    // falls back to all items); the coincident points tie on distance 0 (the order then goes by a, b).
    for (const bool far : {false, true})
        for (const double radius : {0.3, 1.0, 2.5}) {
            std::vector<Eigen::Vector2d> a, b;
            for (int i = 0; i < 400; ++i) a.emplace_back(coord(rng), coord(rng));
            for (int i = 0; i < 350; ++i) b.emplace_back(coord(rng), coord(rng));
            for (int i = 0; i < 12; ++i) a.emplace_back(5.0, 5.0), b.emplace_back(5.0, 5.0);
            if (far) a.emplace_back(1e7, -1e7), b.emplace_back(1e7, -1e7 + 0.1);
            // Points on cell borders and at exactly the radius (excluded: the match is strict).
            a.emplace_back(radius, 0.0);
            b.emplace_back(0.0, 0.0);
            b.emplace_back(2.0 * radius, 0.0);
            a.emplace_back(-radius, -radius);
            b.emplace_back(-radius, -radius + 0.999 * radius);
            std::vector<NodePair> brute;
            for (size_t i = 0; i < a.size(); ++i)
                for (size_t j = 0; j < b.size(); ++j) {
                    const double d2 = (a[i] - b[j]).squaredNorm();
                    if (d2 < radius * radius) brute.push_back({static_cast<int32_t>(i), static_cast<int32_t>(j), d2});
                }
            std::sort(brute.begin(), brute.end(), [](const NodePair& x, const NodePair& y) {
                return std::tie(x.distance2_m2, x.a, x.b) < std::tie(y.distance2_m2, y.a, y.b);
            });
            const std::vector<NodePair> grid = node_pairs_within(a, b, radius);
            ASSERT_EQ(grid.size(), brute.size()) << "radius " << radius;
            for (size_t k = 0; k < grid.size(); ++k) {
                EXPECT_EQ(grid[k].a, brute[k].a);
                EXPECT_EQ(grid[k].b, brute[k].b);
                EXPECT_EQ(grid[k].distance2_m2, brute[k].distance2_m2);
            }
        }
}

// Above 65,536 pairs the sort goes by buckets of the distance's bits, then each bucket: the order must still be
// (distance, a, b) exactly, ties at distance 0 and between repeated points included.
TEST(LaneGraph, PairOrderOfAManyPairSetEqualsOneFullSort) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> coord(0.0, 30.0);
    std::vector<Eigen::Vector2d> a, b;
    for (int i = 0; i < 6000; ++i) a.emplace_back(coord(rng), coord(rng));
    for (int i = 0; i < 6000; ++i) b.emplace_back(coord(rng), coord(rng));
    for (int i = 0; i < 40; ++i) a.emplace_back(7.0, 7.0), b.emplace_back(7.0, 7.0), b.emplace_back(7.5, 7.0);
    std::vector<NodePair> brute;
    for (size_t i = 0; i < a.size(); ++i)
        for (size_t j = 0; j < b.size(); ++j) {
            const double d2 = (a[i] - b[j]).squaredNorm();
            if (d2 < 1.0) brute.push_back({static_cast<int32_t>(i), static_cast<int32_t>(j), d2});
        }
    ASSERT_GT(brute.size(), 100000u);
    std::sort(brute.begin(), brute.end(), [](const NodePair& x, const NodePair& y) {
        return std::tie(x.distance2_m2, x.a, x.b) < std::tie(y.distance2_m2, y.a, y.b);
    });
    const std::vector<NodePair> got = node_pairs_within(a, b, 1.0);
    ASSERT_EQ(got.size(), brute.size());
    for (size_t k = 0; k < got.size(); ++k)
        ASSERT_TRUE(got[k].a == brute[k].a && got[k].b == brute[k].b && got[k].distance2_m2 == brute[k].distance2_m2)
            << "pair " << k;
}

TEST(LaneGraph, GreedyMatchTakesTheNearestPairsFirst) {
    // a0 is 0.1 from b0 and 0.3 from b1; a1 is 0.2 from b0: greedy gives (a0, b0), then a1 has nothing left,
    // although (a0, b1) + (a1, b0) would match both.
    const std::vector<Eigen::Vector2d> a{{0, 0}, {0.3, 0}}, b{{0.1, 0}, {-0.3, 0}};
    const std::vector<NodePair> pairs = node_pairs_within(a, b, 0.5);
    ASSERT_EQ(pairs.size(), 3u);
    const std::vector<NodePair> m = greedy_match(pairs, a.size(), b.size());
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m[0].a, 0);
    EXPECT_EQ(m[0].b, 0);
}

TEST(LaneGraph, PathBallsFollowTheLanesOneWayOrBoth) {
    const LaneNodeGraph g = lane_node_graph(tee(), hand());
    const int32_t seed = g.lane_nodes[0][8];  // (8, 0)
    // Forward: (8..10, 0), (11, 0) at 3 m, (10, 1) at 3 m.
    EXPECT_EQ(nodes_within_path(g, seed, 3.0, true).size(), 5u);
    // Both ways also (5..7, 0).
    EXPECT_EQ(nodes_within_path(g, seed, 3.0, false).size(), 8u);
    // Against a brute-force ball: path length along the tee is |x - 8| on the line, 2 + y up lane 2.
    const std::vector<int32_t> ball = nodes_within_path(g, seed, 4.5, false);
    size_t expected = 0;
    for (const Eigen::Vector2d& p : g.points_local) {
        const double d = p.x() == 10.0 && p.y() > 0.0 ? 2.0 + p.y() : std::abs(p.x() - 8.0);
        if (d <= 4.5) ++expected;
    }
    EXPECT_EQ(ball.size(), expected);
}

// The ball walks the chains and queues only branch nodes: it must give the set a plain Dijkstra over every node
// gives (the same sums in the same order), on graphs that branch, merge, loop and carry parallel edges.
TEST(LaneGraph, PathBallEqualsPlainDijkstra) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> step(0.3, 1.2);
    for (int trial = 0; trial < 30; ++trial) {
        LaneNodeGraph g;
        const int chains = 3 + static_cast<int>(rng() % 10);
        std::vector<int32_t> ends;
        for (int c = 0; c < chains; ++c) {
            const int n = 1 + static_cast<int>(rng() % 30);
            for (int i = 0; i < n; ++i) {
                g.points_local.emplace_back(static_cast<double>(i), static_cast<double>(c));
                const auto v = static_cast<int32_t>(g.points_local.size() - 1);
                if (i > 0) g.edges.push_back({v - 1, v, step(rng)});
            }
            ends.push_back(static_cast<int32_t>(g.points_local.size()) - n);
            ends.push_back(static_cast<int32_t>(g.points_local.size()) - 1);
        }
        // Joints between chain ends and interior nodes, loops, parallel edges.
        const auto node = [&]() { return static_cast<int32_t>(rng() % g.points_local.size()); };
        for (int j = 0; j < chains; ++j) {
            g.edges.push_back({ends[rng() % ends.size()], node(), step(rng)});
            if (j % 3 == 0) g.edges.push_back({g.edges.back().from, g.edges.back().to, step(rng)});
        }
        for (const bool directed : {true, false}) {
            // The reference: a binary heap over every node (the ball before the chains were walked).
            std::vector<std::vector<std::pair<int32_t, double>>> adj(g.points_local.size());
            for (const auto& e : g.edges) {
                adj[static_cast<size_t>(e.from)].push_back({e.to, e.length_m});
                if (!directed) adj[static_cast<size_t>(e.to)].push_back({e.from, e.length_m});
            }
            detail::PathBall ball(g, directed);
            for (int s = 0; s < 15; ++s) {
                const int32_t seed = node();
                const double budget = 0.5 + static_cast<double>(rng() % 40);
                const double limit = budget * (1.0 + 1e-12) + 1e-9;
                std::vector<double> d(g.points_local.size(), std::numeric_limits<double>::infinity());
                std::priority_queue<std::pair<double, int32_t>, std::vector<std::pair<double, int32_t>>, std::greater<>>
                    q;
                d[static_cast<size_t>(seed)] = 0.0;
                q.push({0.0, seed});
                std::vector<int32_t> want;
                while (!q.empty()) {
                    const auto [dv, v] = q.top();
                    q.pop();
                    if (dv > d[static_cast<size_t>(v)]) continue;
                    want.push_back(v);
                    for (const auto& [u, len] : adj[static_cast<size_t>(v)]) {
                        const double du = dv + len;
                        if (du > limit || du >= d[static_cast<size_t>(u)]) continue;
                        d[static_cast<size_t>(u)] = du;
                        q.push({du, u});
                    }
                }
                std::vector<int32_t> got = ball.within(seed, budget);
                ASSERT_EQ(got.front(), seed);
                std::sort(got.begin(), got.end());
                std::sort(want.begin(), want.end());
                ASSERT_EQ(got, want) << "trial " << trial << " seed " << seed << " budget " << budget
                                     << (directed ? " directed" : " both ways");
            }
        }
    }
}

// TOPO's per-seed matching against brute force: for every seed, the global pairs filtered to the two balls and
// matched greedily in order. Random chains of nodes 0.5 m apart, crossing each other, so balls share many pairs.
TEST(LaneGraph, TopoSubgraphMatchingEqualsBruteForce) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> coord(-15.0, 15.0), turn(-0.4, 0.4), jitter(-0.4, 0.4);
    const auto random_graph = [&](int chains, bool noisy, int nodes) {
        LaneNodeGraph g;
        for (int c = 0; c < chains; ++c) {
            Eigen::Vector2d p(coord(rng), coord(rng));
            double heading = coord(rng);
            for (int i = 0; i < nodes; ++i) {
                const Eigen::Vector2d q = noisy ? Eigen::Vector2d(p + Eigen::Vector2d(jitter(rng), jitter(rng))) : p;
                g.points_local.push_back(q);
                if (i > 0) {
                    const auto to = static_cast<int32_t>(g.points_local.size() - 1);
                    g.edges.push_back({to - 1, to, (g.points_local[to] - g.points_local[to - 1]).norm()});
                }
                heading += turn(rng);
                p += 0.5 * Eigen::Vector2d(std::cos(heading), std::sin(heading));
            }
        }
        return g;
    };
    // A jittered copy of the truth's chains (160 nodes, 80 m) and a 30 m budget: balls of over 64 nodes with
    // partners, so over 64 first offers (the matcher's radix sort).
    const auto jittered = [&](LaneNodeGraph g) {
        for (Eigen::Vector2d& p : g.points_local) p += Eigen::Vector2d(jitter(rng), jitter(rng));
        for (auto& e : g.edges) e.length_m = (g.points_local[e.to] - g.points_local[e.from]).norm();
        return g;
    };
    for (const double budget : {6.0, 30.0})
        for (const bool directed : {true, false}) {
            const bool long_chains = budget > 10.0;
            LaneNodeGraph c, g;
            if (long_chains) {
                g = random_graph(10, false, 160);
                c = jittered(g);
            } else {
                c = random_graph(12, true, 40);
                g = random_graph(10, false, 40);
            }
            LaneGraphOptions o;
            o.match_radius_m = 1.5;
            o.topo_budget_m = budget;
            o.topo_seed_stride = 3;
            o.topo_directed = directed;
            const detail::GeoTopo got = detail::geo_topo(c, g, o);
            ASSERT_GT(got.matches.size(), 100u);
            detail::PathBall ball_c(c, directed), ball_g(g, directed);
            double sum_p = 0.0, sum_r = 0.0;
            int64_t seeds = 0;
            for (size_t k = 0; k < got.matches.size(); k += 3) {
                const std::vector<int32_t> cs = ball_c.within(got.matches[k].a, o.topo_budget_m);
                const std::vector<int32_t> gs = ball_g.within(got.matches[k].b, o.topo_budget_m);
                std::vector<bool> in_c(c.points_local.size(), false), in_g(g.points_local.size(), false);
                for (const int32_t v : cs) in_c[static_cast<size_t>(v)] = true;
                for (const int32_t v : gs) in_g[static_cast<size_t>(v)] = true;
                std::vector<NodePair> sub;
                for (const NodePair& p : got.pairs)
                    if (in_c[static_cast<size_t>(p.a)] && in_g[static_cast<size_t>(p.b)]) sub.push_back(p);
                const auto matched =
                    static_cast<double>(greedy_match(sub, c.points_local.size(), g.points_local.size()).size());
                sum_p += matched / static_cast<double>(cs.size());
                sum_r += matched / static_cast<double>(gs.size());
                ++seeds;
            }
            ASSERT_EQ(got.metrics.topo_seeds, seeds);
            EXPECT_DOUBLE_EQ(got.metrics.topo_mean.precision, sum_p / static_cast<double>(seeds));
            EXPECT_DOUBLE_EQ(got.metrics.topo_mean.recall, sum_r / static_cast<double>(seeds));
            EXPECT_LT(got.metrics.topo_mean.precision, 0.99);  // the noise and the crossings leave nodes unmatched
            // On several threads: the same figures to the bit.
            LaneGraphOptions threaded = o;
            threaded.threads = 3;
            const detail::GeoTopo t = detail::geo_topo(c, g, threaded);
            EXPECT_EQ(t.metrics.topo_seeds, got.metrics.topo_seeds);
            EXPECT_EQ(t.metrics.topo_mean.precision, got.metrics.topo_mean.precision);
            EXPECT_EQ(t.metrics.topo_mean.recall, got.metrics.topo_mean.recall);
        }
}

TEST(LaneGraph, IdenticalGraphsScoreOne) {
    const LaneGraphMetrics m = lane_graph_metrics(tee(), tee(), hand());
    EXPECT_EQ(m.constructed_nodes, 31);
    EXPECT_EQ(m.matched_nodes, 31);
    EXPECT_EQ(m.topo_seeds, 31);
    expect_perfect(m);
    EXPECT_EQ(m.routing.ground_truth_pairs, 2);  // (0, 1), (0, 2)
    EXPECT_EQ(m.routing.connected_pairs, 2);
    // Defaults: every 10th of the matches seeds a sub-graph.
    const LaneGraphMetrics d = lane_graph_metrics(tee(), tee());
    EXPECT_EQ(d.topo_seeds, (d.matched_nodes + 9) / 10);
    expect_perfect(d);
}

TEST(LaneGraph, RemovedLaneLowersRecallByHand) {
    Map c = tee();
    c.lanes.pop_back();
    c.lanes[0].successors = {1};
    const LaneGraphMetrics m = lane_graph_metrics(c, tee(), hand());
    EXPECT_EQ(m.constructed_nodes, 21);
    EXPECT_EQ(m.matched_nodes, 21);
    EXPECT_DOUBLE_EQ(m.geo.precision, 1.0);
    EXPECT_DOUBLE_EQ(m.geo.recall, 21.0 / 31.0);
    // 21 seeds along y = 0; the ground truth's ball also holds lane-2 nodes at x = 9 (1), 10 (2), 11 (1).
    const double mean_r = (18.0 + 5.0 / 6 + 5.0 / 7 + 5.0 / 6) / 21.0;
    EXPECT_DOUBLE_EQ(m.topo_mean.precision, 1.0);
    EXPECT_NEAR(m.topo_mean.recall, mean_r, 1e-12);
    EXPECT_DOUBLE_EQ(m.topo.precision, 1.0);
    EXPECT_NEAR(m.topo.recall, 21.0 / 31.0 * mean_r, 1e-12);
    // (0, 1) still routes; (0, 2) has no constructed lane.
    EXPECT_EQ(m.routing.checked_pairs, 2);
    EXPECT_EQ(m.routing.mapped_pairs, 1);
    EXPECT_EQ(m.routing.connected_pairs, 1);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 0.5);
    EXPECT_DOUBLE_EQ(m.routing.connected_of_mapped_share(), 1.0);
    EXPECT_EQ(m.routing.mapped_lanes, 2);
}

TEST(LaneGraph, AFalseConnectionLowersTheRoutesPrecisionNotTheirRecall) {
    // The truth turns left nowhere (lane 2 is there, but lane 0 does not lead into it); the map does.
    Map truth = tee();
    truth.lanes[0].successors = {1};
    const LaneGraphMetrics m = lane_graph_metrics(tee(), truth, hand());
    // Recall: the truth's one pair (0, 1) is joined in the map.
    EXPECT_EQ(m.routing.checked_pairs, 1);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 1.0);
    // Precision: of the map's pairs (0, 1) and (0, 2), only the first is joined in the truth.
    EXPECT_EQ(m.routing_reverse.checked_pairs, 2);
    EXPECT_EQ(m.routing_reverse.connected_pairs, 1);
    EXPECT_DOUBLE_EQ(m.routing_reverse.connected_share(), 0.5);
    // The same maps the other way round swap the two.
    const LaneGraphMetrics back = lane_graph_metrics(truth, tee(), hand());
    EXPECT_DOUBLE_EQ(back.routing.connected_share(), 0.5);
    EXPECT_DOUBLE_EQ(back.routing_reverse.connected_share(), 1.0);
}

TEST(LaneGraph, LaneShiftedBeyondTheRadiusLowersBothByHand) {
    Map c = tee();
    c.lanes[1].centerline_local = {{10, -1}, {20, -1}};  // 1 m > 0.5 m away; joined to lane 0 by a 1 m gap
    const LaneGraphMetrics m = lane_graph_metrics(c, tee(), hand());
    EXPECT_EQ(m.constructed_nodes, 32);
    EXPECT_EQ(m.matched_nodes, 21);
    EXPECT_DOUBLE_EQ(m.geo.precision, 21.0 / 32.0);
    EXPECT_DOUBLE_EQ(m.geo.recall, 21.0 / 31.0);
    // Seeds at (10, 0): 5 of 7 on both sides; (9, 0) and (10, 1): 5 of 6; the other 18: all.
    const double mean = (18.0 + 5.0 / 7 + 5.0 / 6 + 5.0 / 6) / 21.0;
    EXPECT_NEAR(m.topo_mean.precision, mean, 1e-12);
    EXPECT_NEAR(m.topo_mean.recall, mean, 1e-12);
    EXPECT_NEAR(m.topo.precision, 21.0 / 32.0 * mean, 1e-12);
    EXPECT_NEAR(m.topo.recall, 21.0 / 31.0 * mean, 1e-12);
    EXPECT_NEAR(m.geo.f1(), 2.0 * (21.0 / 32) * (21.0 / 31) / (21.0 / 32 + 21.0 / 31), 1e-12);
    EXPECT_EQ(m.routing.mapped_pairs, 1);  // ground-truth lane 1 has no matched node of its own
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 0.5);
}

TEST(LaneGraph, CutSuccessorLinkLowersTopoAndRoutingByHand) {
    Map c = tee();
    c.lanes[0].successors = {1};  // lane 2 still starts at (10, 0), but is not reached from lane 0
    const LaneGraphMetrics m = lane_graph_metrics(c, tee(), hand());
    // Lane 2's first node is no longer lane 0's last: 32 nodes, and the extra one at (10, 0) loses the
    // greedy tie to lane 0's (lower index).
    EXPECT_EQ(m.constructed_nodes, 32);
    EXPECT_EQ(m.matched_nodes, 31);
    EXPECT_DOUBLE_EQ(m.geo.precision, 31.0 / 32.0);
    EXPECT_DOUBLE_EQ(m.geo.recall, 1.0);
    // Seeds (9, 0), (10, 0), (11, 0): recall 5/6, 5/7, 5/6 (lane 2 unreachable); (10, 1): 4 of 6; 27 others: 1.
    EXPECT_DOUBLE_EQ(m.topo_mean.precision, 1.0);
    const double mean_r = (27.0 + 5.0 / 6 + 5.0 / 7 + 5.0 / 6 + 4.0 / 6) / 31.0;
    EXPECT_NEAR(m.topo_mean.recall, mean_r, 1e-12);
    EXPECT_NEAR(m.topo.precision, 31.0 / 32.0, 1e-12);
    EXPECT_NEAR(m.topo.recall, mean_r, 1e-12);
    EXPECT_EQ(m.routing.mapped_pairs, 2);
    EXPECT_EQ(m.routing.connected_pairs, 1);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 0.5);
}

TEST(LaneGraph, ReversedLanesFoolGeoAndTopoButNotRouting) {
    Map c = tee();
    // Every lane drawn backwards, links reversed: (1 -> 0), (2 -> 0).
    for (Lane& l : c.lanes) std::reverse(l.centerline_local.begin(), l.centerline_local.end());
    c.lanes[0].successors = {};
    c.lanes[1].successors = {0};
    c.lanes[2].successors = {0};
    const LaneGraphMetrics m = lane_graph_metrics(c, tee(), hand());
    EXPECT_DOUBLE_EQ(m.geo.f1(), 1.0);
    EXPECT_DOUBLE_EQ(m.topo.f1(), 1.0);  // sub-graphs grow both ways, as the reference's
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 0.0);
    LaneGraphOptions directed = hand();
    directed.topo_directed = true;
    EXPECT_LT(lane_graph_metrics(c, tee(), directed).topo.f1(), 0.9);
    EXPECT_DOUBLE_EQ(lane_graph_metrics(tee(), tee(), directed).topo.f1(), 1.0);
}

TEST(LaneGraph, OneLongConstructedLaneRoutesAlongItself) {
    Map one;
    one.lanes = {lane({{0, 0}, {20, 0}})};  // ground-truth lanes 0 and 1 as one lane
    Map gt = tee();
    gt.lanes.pop_back();
    gt.lanes[0].successors = {1};
    const LaneGraphMetrics m = lane_graph_metrics(one, gt, hand());
    EXPECT_DOUBLE_EQ(m.geo.f1(), 1.0);
    EXPECT_EQ(m.routing.connected_pairs, 1);
    // Drawn backwards, the long lane holds lane 1's part before lane 0's: no route.
    std::reverse(one.lanes[0].centerline_local.begin(), one.lanes[0].centerline_local.end());
    EXPECT_EQ(lane_graph_metrics(one, gt, hand()).routing.connected_pairs, 0);
}

TEST(LaneGraph, ACounterpartCoversHalfTheLane) {
    Map c = tee();
    c.lanes[2].centerline_local = {{10, 0}, {10, 2}};  // a 2 m stub where the 10 m turn should be
    const LaneGraphMetrics m = lane_graph_metrics(c, tee(), hand());
    // The turn's own nodes (10, 1..10): 2 of 10 have a constructed node within 0.5 m, < 50 %.
    EXPECT_EQ(m.routing.mapped_lanes, 2);
    EXPECT_EQ(m.routing.connected_pairs, 1);
    LaneGraphOptions lenient = hand();
    lenient.route_min_coverage = 0.2;
    const LaneGraphMetrics l = lane_graph_metrics(c, tee(), lenient);
    EXPECT_EQ(l.routing.mapped_lanes, 3);
    EXPECT_EQ(l.routing.connected_pairs, 2);
    lenient.route_min_coverage = 1.5;
    EXPECT_THROW(lane_graph_metrics(c, tee(), lenient), Error);
}

TEST(LaneGraph, LinksOrientDerivedCentreLines) {
    // Lane 0 has boundaries only, its "left" at y = -1: by handedness it would run -x, but it is lane 1's
    // predecessor and lane 1 starts at (10, 0), so it ends there.
    Map map;
    map.boundaries.resize(2);
    map.boundaries[0].points_local = {{0, -1}, {10, -1}};
    map.boundaries[1].points_local = {{0, 1}, {10, 1}};
    Lane derived;
    derived.left = {0};
    derived.right = {1};
    derived.successors = {1};
    map.lanes = {derived, lane({{10, 0}, {20, 0}})};
    std::vector<std::vector<Eigen::Vector2d>> centre = lane_centerlines(map);
    EXPECT_NEAR((centre[0].front() - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((centre[0].back() - Eigen::Vector2d(10, 0)).norm(), 0.0, 1e-12);
    // Without the link, handedness decides.
    map.lanes[0].successors.clear();
    centre = lane_centerlines(map);
    EXPECT_NEAR((centre[0].front() - Eigen::Vector2d(10, 0)).norm(), 0.0, 1e-12);
}

TEST(LaneGraph, RoutePairsAreSampledDeterministically) {
    Map chain;  // 40 lanes of 2 m in a row: 40 x 39 / 2 = 780 ordered pairs
    for (int i = 0; i < 40; ++i)
        chain.lanes.push_back(
            lane({{2.0 * i, 0}, {2.0 * i + 2.0, 0}}, i + 1 < 40 ? std::vector<int>{i + 1} : std::vector<int>{}));
    Map cut = chain;
    cut.lanes[19].successors = {};  // pairs across 19 -> 20: 20 x 20 = 400 of 780 broken
    LaneGraphOptions o = hand();
    const LaneGraphMetrics all = lane_graph_metrics(cut, chain, o);
    EXPECT_EQ(all.routing.ground_truth_pairs, 780);
    EXPECT_EQ(all.routing.checked_pairs, 780);
    EXPECT_EQ(all.routing.connected_pairs, 380);
    o.max_route_pairs = 100;
    const LaneGraphMetrics a = lane_graph_metrics(cut, chain, o), b = lane_graph_metrics(cut, chain, o);
    EXPECT_EQ(a.routing.ground_truth_pairs, 780);
    EXPECT_EQ(a.routing.checked_pairs, 100);
    EXPECT_EQ(a.routing.connected_pairs, b.routing.connected_pairs);
    EXPECT_NEAR(a.routing.connected_share(), 380.0 / 780.0, 0.15);
    o.route_seed = 2;
    EXPECT_EQ(lane_graph_metrics(cut, chain, o).routing.checked_pairs, 100);
    // Pairs from 4 evenly spaced lanes (0, 10, 20, 30): 39 + 29 + 19 + 9 = 96 pairs, of which the cut breaks
    // 20 from lane 0 and 20 from lane 10.
    o = hand();
    o.max_route_sources = 4;
    const LaneGraphMetrics few = lane_graph_metrics(cut, chain, o);
    EXPECT_EQ(few.routing.ground_truth_pairs, 96);
    EXPECT_EQ(few.routing.checked_pairs, 96);
    EXPECT_EQ(few.routing.connected_pairs, 56);
    o.max_route_sources = 40;
    EXPECT_EQ(lane_graph_metrics(cut, chain, o).routing.connected_pairs, 380);
}

TEST(LaneGraph, EmptyMapsAreUndefinedNotPerfect) {
    const LaneGraphMetrics m = lane_graph_metrics(Map{}, tee(), hand());
    EXPECT_TRUE(std::isnan(m.geo.precision));
    EXPECT_DOUBLE_EQ(m.geo.recall, 0.0);
    EXPECT_DOUBLE_EQ(m.geo.f1(), 0.0);
    EXPECT_DOUBLE_EQ(m.topo.recall, 0.0);
    EXPECT_DOUBLE_EQ(m.routing.connected_share(), 0.0);
    const LaneGraphMetrics none = lane_graph_metrics(Map{}, Map{}, hand());
    EXPECT_TRUE(std::isnan(none.geo.f1()));
    EXPECT_TRUE(std::isnan(none.routing.connected_share()));
}

TEST(LaneGraph, LanesFromADirectedCentreLineGraph) {
    host::hdmap::LaneGraph g;
    for (int i = 0; i < 10; ++i) g.nodes_m.emplace_back(i, 0.0);
    g.edges = {{0, 1, false}, {1, 2, false},   // way 0 -> 2
               {2, 3, false}, {3, 4, false},   // way on from 2
               {2, 5, true},  {5, 6, true},    // a link turning off at 2
               {6, 7, false},                  // a way after the link: kind changes at 6
               {8, 9, false}, {9, 8, false}};  // a cycle
    const std::vector<Lane> lanes = lanes_from_graph(g);
    ASSERT_EQ(lanes.size(), 5u);
    EXPECT_EQ(lanes[0].centerline_local.size(), 3u);  // 0, 1, 2
    EXPECT_EQ(lanes[0].successors, (std::vector<int>{1, 2}));
    EXPECT_EQ(lanes[1].kind, "way");
    EXPECT_EQ(lanes[2].kind, "link");
    EXPECT_TRUE(lanes[2].is_intersection);
    EXPECT_EQ(lanes[2].successors, (std::vector<int>{3}));
    EXPECT_EQ(lanes[4].centerline_local.size(), 3u);  // 8, 9, 8
    EXPECT_EQ(lanes[4].successors, (std::vector<int>{4}));
    g.edges.push_back({0, 42, false});
    EXPECT_THROW(lanes_from_graph(g), Error);
}

TEST(LaneGraph, InTheReportOnlyWhenBothMapsHaveLanes) {
    Map c = tee();
    c.lanes.pop_back();
    c.lanes[0].successors = {1};
    const Report r = evaluate_maps(c, tee(), EvalOptions{}, hand());
    ASSERT_TRUE(r.lane_graph);
    const nlohmann::json j = to_json(r);
    EXPECT_EQ(j["lane_graph"]["options"]["match_radius_m"], 0.5);
    EXPECT_EQ(j["lane_graph"]["matched_nodes"], 21);
    EXPECT_EQ(j["lane_graph"]["geo"]["precision"], 1.0);
    EXPECT_NEAR(j["lane_graph"]["geo"]["recall"].get<double>(), 21.0 / 31.0, 1e-12);
    EXPECT_EQ(j["lane_graph"]["topo"]["seeds"], 21);
    EXPECT_EQ(j["lane_graph"]["routing"]["connected_share"], 0.5);
    EXPECT_EQ(j["lane_graph"]["routing"]["mapped_pairs"], 1);
    EXPECT_EQ(nlohmann::json::parse(j.dump()), j);
    const std::string md = to_markdown(r);
    EXPECT_NE(md.find("| GEO | 1.0000 | 0.6774 | 0.8077 |"), std::string::npos) << md;
    EXPECT_NE(md.find("Routing: 1 of 2 ground-truth lane pairs joined by a route (50.00 %; 100.00 %"),
              std::string::npos)
        << md;
    // No lanes on one side (lane-line maps, the mapper's maps until they have lanes): no section, JSON null.
    const Report none = evaluate_maps(Map{}, tee());
    EXPECT_FALSE(none.lane_graph);
    EXPECT_TRUE(to_json(none)["lane_graph"].is_null());
    EXPECT_EQ(to_markdown(none).find("## Lane graph"), std::string::npos);
}
