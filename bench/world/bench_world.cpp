// The aerial renderer's throughput: labelled 256 x 256 tiles (render + hdmap::rasterize_lanes) on one core.
// Issue 5 asks for >= 100 tiles/s. Maps: a procedural town, and Karlsruhe when ../shared/data is present.
#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>

#include <filesystem>
#include <memory>

#include "host/hdmap/io.h"
#include "host/hdmap/rasterize.h"
#include "host/world/render.h"
#include "host/world/town.h"

namespace {

using namespace host::world;

struct World {
    host::hdmap::Map map;
    std::vector<Polygon> extra;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<AerialRenderer> renderer;
    std::unique_ptr<host::hdmap::SegmentIndex> index;
    std::vector<host::geo::TileGeometry> tiles;
};

std::unique_ptr<World> make_world(host::hdmap::Map map, std::vector<Polygon> extra) {
    auto w = std::make_unique<World>();
    w->map = std::move(map);
    w->extra = std::move(extra);
    SceneConfig cfg;
    w->scene = std::make_unique<Scene>(build_scene(w->map, cfg, w->extra));
    w->renderer = std::make_unique<AerialRenderer>(*w->scene, 1);
    w->index = std::make_unique<host::hdmap::SegmentIndex>(w->map);
    // Road-aligned tiles along the lanes, as the dataset writer places them.
    for (const Polyline& l : lane_centrelines(w->map)) {
        if (l.size() < 4) continue;
        host::geo::TileGeometry t;
        t.centre_local = l[l.size() / 2];
        const Eigen::Vector2d d = l[l.size() / 2 + 1] - l[l.size() / 2 - 1];
        t.heading_rad = std::atan2(d.y(), d.x());
        w->tiles.push_back(t);
    }
    return w;
}

// gap_close: SceneConfig::surface_gap_close_m of the render (0: off), set on the scene so that one scene serves both.
void run(benchmark::State& state, World& w, bool vary, double gap_close_m) {
    w.scene->surface_gap_close_m = gap_close_m;
    cv::setNumThreads(1);  // one core: OpenCV's own pool stays out of the measurement
    cv::Mat rgb;
    std::size_t k = 0;
    for (auto _ : state) {
        const auto& t = w.tiles[k % w.tiles.size()];
        const TileVariation v = vary ? random_variation(k) : TileVariation{};
        w.renderer->render(t, v, rgb);
        cv::Mat lanes = host::hdmap::rasterize_lanes(*w.index, t);
        benchmark::DoNotOptimize(rgb.data);
        benchmark::DoNotOptimize(lanes.data);
        ++k;
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
    state.counters["tiles_per_s"] =
        benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_LabelledTile_Town(benchmark::State& state) {
    static const auto w = [] {
        TownConfig cfg;
        cfg.target_road_length_m = 3000;
        Town t = generate_town(cfg);
        return make_world(std::move(t.map), std::move(t.extra_surface));
    }();
    run(state, *w, state.range(0) != 0, static_cast<double>(state.range(1)));
}
BENCHMARK(BM_LabelledTile_Town)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"variation", "gap_close_m"})
    ->Unit(benchmark::kMillisecond);

void BM_LabelledTile_Karlsruhe(benchmark::State& state) {
    const std::string path = std::string(SIO_SHARED_DIR) + "/data/hdmaps/lanelet2-karlsruhe/mapping_example.osm";
    if (!std::filesystem::exists(path)) {
        state.SkipWithError("needs ../shared/data/hdmaps/lanelet2-karlsruhe: absent");
        return;
    }
    static const auto w = make_world(host::hdmap::read_lanelet2(path), {});
    run(state, *w, state.range(0) != 0, static_cast<double>(state.range(1)));
}
BENCHMARK(BM_LabelledTile_Karlsruhe)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"variation", "gap_close_m"})
    ->Unit(benchmark::kMillisecond);

void BM_BuildScene_Town(benchmark::State& state) {
    TownConfig cfg;
    cfg.target_road_length_m = 3000;
    const Town t = generate_town(cfg);
    for (auto _ : state) {
        Scene s = build_scene(t.map, {}, t.extra_surface);
        benchmark::DoNotOptimize(s.vehicles.data());
    }
}
BENCHMARK(BM_BuildScene_Town)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
