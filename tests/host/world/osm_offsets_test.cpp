// The OSM offset measurement: known offsets and shifts on hand-made lane graphs, the real Miami export over sat_19,
// and the simulated OSM error against the distribution it is configured with.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/world/osm_offsets.h"
#include "host/world/osm_sim.h"

namespace {

using namespace host::world;

// Lanes 3.5 m apart along a straight line from `from` to `to`; offsets to the left of that direction, each lane
// running with it (true) or against it (false).
void add_road(host::hdmap::LaneGraph& g, Eigen::Vector2d from, Eigen::Vector2d to,
              const std::vector<std::pair<double, bool>>& lanes) {
    const Eigen::Vector2d d = (to - from).normalized(), n(-d.y(), d.x());
    for (auto [off, forward] : lanes) {
        const int base = static_cast<int>(g.nodes_m.size());
        for (int k = 0; k <= 20; ++k) {
            const double t = forward ? k / 20.0 : 1.0 - k / 20.0;
            g.nodes_m.push_back(from + t * (to - from) + off * n);
        }
        for (int k = 0; k < 20; ++k) g.edges.push_back({base + k, base + k + 1, false});
    }
}

// A two-way 2 + 2 road east-west, a two-way 1 + 1 road north-south and a one-way 3-lane road east-west, far apart.
host::hdmap::LaneGraph three_roads() {
    host::hdmap::LaneGraph g;
    add_road(g, {0, 0}, {300, 0}, {{-5.25, true}, {-1.75, true}, {1.75, false}, {5.25, false}});
    add_road(g, {-100, 50}, {-100, 350}, {{-1.75, true}, {1.75, false}});
    add_road(g, {0, 200}, {300, 200}, {{-3.5, true}, {0, true}, {3.5, true}});
    return g;
}

MeasuredWay way(Polyline pts, bool oneway, int lanes, const std::string& highway = "secondary") {
    MeasuredWay w;
    w.points_local = std::move(pts);
    w.oneway = oneway;
    w.lanes = lanes;
    w.highway = highway;
    return w;
}

TEST(OsmOffsets, WaysTwoMetresOffTheirRoadsMeasureTwoMetres) {
    const TrueCentres truth = true_centres(three_roads());
    ASSERT_EQ(truth.roads.size(), 3u);
    ASSERT_EQ(truth.carriageways.size(), 5u);  // 2 + 2 directions of the two-way roads and the one-way road
    // Each way 2 m to the left of its road's centre (the centres: y = 0, x = -100, y = 200).
    std::vector<MeasuredWay> ways{way({{20, 2}, {280, 2}}, false, 4),
                                  way({{-102, 70}, {-102, 330}}, false, 2, "residential"),
                                  way({{20, 202}, {280, 202}}, true, 3, "primary")};
    const auto samples = measure_offsets(ways, truth);
    OffsetReport rep = report_offsets(ways, samples, {.fit_shift = false});
    EXPECT_EQ(rep.all.raw.ways, 3);
    EXPECT_EQ(rep.all.raw.matched, rep.all.raw.samples);
    EXPECT_NEAR(rep.all.raw.median_m, 2.0, 1e-6);
    EXPECT_NEAR(rep.all.raw.p90_m, 2.0, 1e-6);
    EXPECT_NEAR(rep.all.raw.max_m, 2.0, 1e-6);
    EXPECT_NEAR(rep.all.raw.median_rotation_deg, 0.0, 1e-6);
    EXPECT_EQ(rep.all.lanes.agree, 3);
    ASSERT_EQ(rep.classes.size(), 3u);  // by name: primary, residential, secondary
    EXPECT_EQ(rep.classes[0].highway, "primary");
    EXPECT_EQ(rep.classes[0].raw.ways, 1);
    EXPECT_NEAR(rep.per_way.offset_median_m, 2.0, 1e-6);
    EXPECT_NEAR(rep.per_way.deviation_p90_m, 0.0, 1e-6);
    // A one-way way against the traffic matches nothing; a wrong lane count is counted as such.
    ways[2] = way({{280, 202}, {20, 202}}, true, 2);
    ways[0].lanes.reset();
    rep = report_offsets(ways, measure_offsets(ways, truth), {.fit_shift = false});
    EXPECT_EQ(rep.all.raw.ways, 2);
    EXPECT_EQ(rep.all.ways_not_in_truth, 1);
    EXPECT_EQ(rep.all.lanes.untagged, 1);
    EXPECT_EQ(rep.all.lanes.agree, 1);
}

TEST(OsmOffsets, AConstantShiftIsFittedAndLeavesNoResidual) {
    const TrueCentres truth = true_centres(three_roads());
    const Eigen::Vector2d shift(1.5, -1.0);
    std::vector<MeasuredWay> ways{
        way({Eigen::Vector2d(20, 0) + shift, Eigen::Vector2d(280, 0) + shift}, false, 4),
        way({Eigen::Vector2d(-100, 70) + shift, Eigen::Vector2d(-100, 330) + shift}, false, 2),
        way({Eigen::Vector2d(20, 200) + shift, Eigen::Vector2d(280, 200) + shift}, true, 3)};
    const OffsetReport rep = report_offsets(ways, measure_offsets(ways, truth));
    EXPECT_NEAR(rep.shift_m.x(), 1.5, 0.01);
    EXPECT_NEAR(rep.shift_m.y(), -1.0, 0.01);
    EXPECT_NEAR(rep.all.raw.median_m, 1.0, 1e-3);  // the east-west ways are 1 m off, the north-south one 1.5 m
    EXPECT_NEAR(rep.all.raw.max_m, 1.5, 1e-3);
    EXPECT_LT(rep.all.residual.max_m, 0.01);
}

TEST(OsmOffsets, OneWayWaysOfADualRoadMatchTheirOwnCarriageway) {
    const TrueCentres truth = true_centres(three_roads());
    // OSM maps the 2 + 2 road as two one-way ways, each on the middle of its two lanes (y = -3.5 and +3.5).
    std::vector<MeasuredWay> ways{way({{20, -3.5}, {280, -3.5}}, true, 2), way({{280, 3.5}, {20, 3.5}}, true, 2)};
    const OffsetReport rep = report_offsets(ways, measure_offsets(ways, truth), {.fit_shift = false});
    EXPECT_EQ(rep.all.raw.ways, 2);
    EXPECT_LT(rep.all.raw.max_m, 1e-6);
    EXPECT_EQ(rep.all.lanes.agree, 2);
    // The same two ways taken as two-way roads are half the road off the road's centre.
    ways[0].oneway = ways[1].oneway = false;
    EXPECT_NEAR(report_offsets(ways, measure_offsets(ways, truth), {.fit_shift = false}).all.raw.median_m, 3.5, 1e-6);
}

TEST(OsmOffsets, RealMiamiExportOverSat19) {
    const std::string data = std::string(SIO_SHARED_DIR) + "/data";
    const std::string osm = data + "/osm/miami/miami-downtown-2024.osm",
                      lanes = data + "/aerial-lanes/sat_19_lanes.json";
    if (!std::filesystem::exists(osm) || !std::filesystem::exists(lanes))
        GTEST_SKIP() << "needs " << osm << " and " << lanes << ": absent";
    const host::hdmap::AerialLanesTile tile = host::hdmap::read_aerial_lanes(lanes);
    const std::vector<MeasuredWay> ways =
        tile_osm_ways(osm, tile, {"primary", "secondary", "tertiary", "residential", "unclassified"});
    const auto inside = [](const Eigen::Vector2d& p) { return std::abs(p.x()) <= 246 && std::abs(p.y()) <= 246; };
    const OffsetReport rep = report_offsets(ways, measure_offsets(ways, true_centres(tile.graph), {}, inside));
    // docs/benchmarks/osm-offsets.md: 44 ways, shift (+0.08, +1.29) m, residual median 0.59 m, p90 1.87 m.
    EXPECT_GE(rep.all.raw.ways, 40);
    EXPECT_GT(rep.all.raw.matched, 0.9 * rep.all.raw.samples);
    EXPECT_NEAR(rep.shift_m.norm(), 1.3, 0.2);
    EXPECT_GT(rep.all.residual.median_m, 0.4);
    EXPECT_LT(rep.all.residual.median_m, 0.8);
    EXPECT_LT(rep.all.residual.p90_m, 2.5);
    EXPECT_LT(rep.all.residual.median_m, rep.all.raw.median_m);  // the shift explains part of the offset
    EXPECT_GT(rep.all.lanes.agree, rep.all.lanes.osm_more + rep.all.lanes.osm_fewer);
}

// Straight roads on a lattice (spacing 100 m more than their length), alternately east-west and north-south.
std::vector<CentrelineRoad> straight_roads(int n, double length_m) {
    std::vector<CentrelineRoad> roads;
    const double pitch = length_m + 100.0;
    for (int i = 0; i < n; ++i) {
        CentrelineRoad r;
        const Eigen::Vector2d o(pitch * (i % 32), pitch * (i / 32));
        r.centre_local = {o, o + (i % 2 ? Eigen::Vector2d(0, length_m) : Eigen::Vector2d(length_m, 0))};
        roads.push_back(r);
    }
    return roads;
}

TEST(OsmSim, WayOffsetsFollowTheConfiguredLogNormal) {
    const std::vector<CentrelineRoad> roads = straight_roads(1000, 150);
    OsmErrorConfig cfg;
    cfg.seed = 7;
    cfg.shift_max_m = 0, cfg.drift_sigma_median_m = 0, cfg.drift_sigma_p90_m = 0;
    const SimulatedOsm osm = simulate_osm(roads, {}, cfg);
    std::vector<MeasuredWay> ways;
    for (const OsmWay& w : osm.ways) {
        MeasuredWay m;
        for (std::int64_t id : w.node_ids) m.points_local.push_back(osm.node(id).p_local);
        ways.push_back(m);
    }
    const OffsetReport rep = report_offsets(ways, measure_offsets(ways, true_centres(roads)), {.fit_shift = false});
    ASSERT_EQ(rep.per_way.ways, 1000);
    EXPECT_NEAR(rep.per_way.offset_median_m, cfg.way_offset_median_m, 0.1 * cfg.way_offset_median_m);
    EXPECT_NEAR(rep.per_way.offset_p90_m, cfg.way_offset_p90_m, 0.15 * cfg.way_offset_p90_m);
    EXPECT_LT(rep.per_way.deviation_p90_m, 1e-6);  // no drift: each way is parallel to its road
    EXPECT_LE(rep.per_way.offset_max_m, cfg.offset_max_m + 1e-9);
}

TEST(OsmSim, DriftAndShiftFollowTheirConfiguration) {
    const std::vector<CentrelineRoad> roads = straight_roads(1000, 400);
    OsmErrorConfig cfg;
    cfg.seed = 11;
    cfg.shift_max_m = 0, cfg.way_offset_median_m = 0, cfg.way_offset_p90_m = 0;
    cfg.simplify_min_m = cfg.simplify_max_m = 0;  // every 1 m sample a node: the drift as drawn
    const SimulatedOsm osm = simulate_osm(roads, {}, cfg);
    std::vector<MeasuredWay> ways;
    for (const OsmWay& w : osm.ways) {
        MeasuredWay m;
        for (std::int64_t id : w.node_ids) m.points_local.push_back(osm.node(id).p_local);
        ways.push_back(m);
    }
    // The lateral error every metre (the offset is 0): per way its standard deviation, and the correlation one
    // correlation length on over all ways.
    // (The steepest drifts turn a way by more than the default 30 degrees; the roads are 100 m apart.)
    const auto samples = measure_offsets(ways, true_centres(roads), {.step_m = 1.0, .max_angle_deg = 80.0});
    std::vector<std::vector<double>> lat(ways.size());
    for (const OffsetSample& s : samples) {
        ASSERT_TRUE(s.matched);
        lat[static_cast<std::size_t>(s.way)].push_back(s.lateral_m);
    }
    std::vector<double> sigmas;
    double c0 = 0, c_corr = 0;
    const auto lag = static_cast<std::size_t>(cfg.drift_correlation_m);
    for (const auto& l : lat) {
        double ss = 0;
        for (double v : l) ss += v * v;
        sigmas.push_back(std::sqrt(ss / static_cast<double>(l.size())));
        for (std::size_t i = 0; i + lag < l.size(); ++i) c0 += l[i] * l[i], c_corr += l[i] * l[i + lag];
    }
    // The knots have the configured standard deviation; linear between knots 10 m apart (knot correlation
    // rho = exp(-10 / 13)) the variance averages to (2 + rho) / 3 of it, and the correlation 13 m on is 0.49.
    const double rho = std::exp(-cfg.drift_step_m / cfg.drift_correlation_m), rms = std::sqrt((2 + rho) / 3);
    EXPECT_NEAR(quantile(sigmas, 0.5), rms * cfg.drift_sigma_median_m, 0.1 * cfg.drift_sigma_median_m);
    EXPECT_NEAR(quantile(sigmas, 0.9), rms * cfg.drift_sigma_p90_m, 0.15 * cfg.drift_sigma_p90_m);
    EXPECT_NEAR(c_corr / c0, 0.49, 0.08);
    // The region's shift: one vector for all nodes, magnitude uniform in [0, shift_max_m] over seeds.
    OsmErrorConfig only_shift;
    only_shift.way_offset_median_m = only_shift.way_offset_p90_m = 0;
    only_shift.drift_sigma_median_m = only_shift.drift_sigma_p90_m = 0;
    double sum = 0;
    for (std::uint64_t seed = 1; seed <= 200; ++seed) {
        only_shift.seed = seed;
        const SimulatedOsm s = simulate_osm(straight_roads(4, 100), {}, only_shift);
        EXPECT_LE(s.shift_m.norm(), only_shift.shift_max_m + 1e-9);
        for (const OsmNode& node : s.nodes) EXPECT_NEAR(node.error_m, s.shift_m.norm(), 1e-9);
        sum += s.shift_m.norm();
    }
    EXPECT_NEAR(sum / 200, only_shift.shift_max_m / 2, 0.1);
}

}  // namespace
