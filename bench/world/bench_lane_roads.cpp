// Roads from a lane graph joined at junctions (host/world/lane_roads derive_road_network: what `sio-world
// osm-prior` runs) against the size of the map: the cost must grow linearly with the km of lanes (issue 27: a 1.5 MB
// OpenDRIVE motorway took minutes). Two families, each at 1x to 32x: a generated motorway (3 + 3 lanes,
// meandering, heading 45 degrees so its bounding box grows with the square of its length), and a real map
// (MONAEast.xodr from ../shared/data) repeated on a grid. Counter `lane_km_per_s`: flat when linear.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>

#include "host/hdmap/io.h"
#include "host/world/lane_roads.h"

namespace {

using host::hdmap::LaneGraph;

// Lane centre lines 1 m apart along a reference line of `km` kilometres that turns 0.125 rad every 250 m, left
// for 2 km, then right for 2 km.
LaneGraph motorway(double km) {
    std::vector<Eigen::Vector2d> ref;
    std::vector<double> heading;
    Eigen::Vector2d p(0, 0);
    double h = M_PI / 4;
    const int n = static_cast<int>(km * 1000);
    for (int i = 0; i <= n; ++i) {
        ref.push_back(p);
        heading.push_back(h);
        const double k = ((i / 2000) % 2 == 0 ? 1.0 : -1.0) / 1200.0;
        h += k;
        p += Eigen::Vector2d(std::cos(h), std::sin(h));
    }
    LaneGraph g;
    for (double offset : {-8.75, -5.25, -1.75, 1.75, 5.25, 8.75}) {
        const int first = static_cast<int>(g.nodes_m.size());
        for (std::size_t i = 0; i < ref.size(); ++i) {
            const std::size_t k = offset < 0 ? i : ref.size() - 1 - i;  // left lanes run the other way
            g.nodes_m.push_back(ref[k] + offset * Eigen::Vector2d(-std::sin(heading[k]), std::cos(heading[k])));
        }
        for (int k = first; k + 1 < static_cast<int>(g.nodes_m.size()); ++k) g.edges.push_back({k, k + 1, false});
    }
    return g;
}

double lane_km(const LaneGraph& g) {
    double m = 0;
    for (const auto& e : g.edges)
        m += (g.nodes_m[static_cast<std::size_t>(e.to)] - g.nodes_m[static_cast<std::size_t>(e.from)]).norm();
    return m / 1000;
}

void run(benchmark::State& state, const LaneGraph& g) {
    size_t roads = 0;
    for (auto _ : state) roads = host::world::derive_road_network(g, {}).roads.size();
    const double km = lane_km(g);
    state.counters["lane_km"] = km;
    state.counters["roads"] = static_cast<double>(roads);
    state.counters["lane_km_per_s"] =
        benchmark::Counter(km * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_RoadsFromLanes_Motorway(benchmark::State& state) { run(state, motorway(static_cast<double>(state.range(0)))); }
BENCHMARK(BM_RoadsFromLanes_Motorway)
    ->ArgName("road_km")
    ->RangeMultiplier(2)
    ->Range(10, 320)
    ->Unit(benchmark::kMillisecond);

void BM_RoadsFromLanes_MonaRepeated(benchmark::State& state) {
    const std::filesystem::path file =
        std::filesystem::path(SIO_SHARED_DIR) / "data/hdmaps/opendrive-munich-mona/MONAEast.xodr";
    if (!std::filesystem::exists(file)) {
        state.SkipWithError("../shared/data absent");
        return;
    }
    static const LaneGraph one = host::world::lane_graph_of(host::hdmap::read_opendrive(file.string()));
    // Copies on a grid 450 m apart (the map spans ~360 x 280 m), as a city of the same streets would be.
    const int copies = static_cast<int>(state.range(0)), cols = static_cast<int>(std::ceil(std::sqrt(copies)));
    LaneGraph g;
    for (int c = 0; c < copies; ++c) {
        const Eigen::Vector2d shift(450.0 * (c % cols), 450.0 * (c / cols));
        const int base = static_cast<int>(g.nodes_m.size());
        for (const auto& p : one.nodes_m) g.nodes_m.push_back(p + shift);
        for (auto e : one.edges) g.edges.push_back({e.from + base, e.to + base, e.is_link});
    }
    run(state, g);
}
BENCHMARK(BM_RoadsFromLanes_MonaRepeated)
    ->ArgName("copies")
    ->RangeMultiplier(2)
    ->Range(1, 32)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
