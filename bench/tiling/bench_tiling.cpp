// Tile preparation (crop + resample + mask + road fit) from an in-memory mosaic on one thread.
// Target: >= 300 tiles/s (issue 4), so that preparation never starves the engine.
#include "host/tiling/raster.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

namespace {

using host::tiling::LocalRoad;

// A 1024 m x 1024 m region at 0.25 m/px (4096 x 4096 RGB noise, 48 MiB) with a street grid every 80 m and
// gently curving avenues: about 26 km of road, the density of a city centre.
struct Scene {
    host::tiling::Mosaic mosaic;
    host::tiling::RoadNetwork network;
    std::vector<host::tiling::TileSpec> tiles;
};

std::vector<LocalRoad> city_roads() {
    std::vector<LocalRoad> roads;
    for (double c = -480.0; c <= 480.0; c += 80.0) {
        LocalRoad ew, ns;
        for (double t = -500.0; t <= 500.0; t += 10.0) {
            ew.points_local.emplace_back(t, c + 6.0 * std::sin(t / 90.0));  // curving east-west avenues
            ns.points_local.emplace_back(c, t);                             // straight north-south streets
        }
        ew.width_m = 10.5;
        ns.width_m = 5.5;
        roads.push_back(std::move(ew));
        roads.push_back(std::move(ns));
    }
    return roads;
}

const Scene& scene(host::tiling::Orientation orientation) {
    static std::unique_ptr<Scene> cached[2];
    auto& s = cached[static_cast<int>(orientation)];
    if (s) return *s;
    s = std::make_unique<Scene>(
        Scene{{}, host::tiling::make_road_network(city_roads(), host::geo::LocalFrame({47.14, 9.52})), {}});
    s->mosaic.image.create(4096, 4096, CV_8UC3);
    cv::randu(s->mosaic.image, cv::Scalar::all(0), cv::Scalar::all(255));
    s->mosaic.top_left_local = {-512.0, 512.0};
    s->mosaic.gsd_m_per_px = 0.25;
    host::tiling::TilingConfig cfg;
    cfg.orientation = orientation;
    s->tiles = host::tiling::place_tiles(s->network, cfg);
    return *s;
}

void set_counters(benchmark::State& state) {
    state.SetItemsProcessed(state.iterations());  // items/s = tiles/s
    state.SetBytesProcessed(state.iterations() * 256 * 256 * 3);
}

void BM_PrepareTile(benchmark::State& state) {
    const auto orientation = static_cast<host::tiling::Orientation>(state.range(0));
    const Scene& s = scene(orientation);
    const host::tiling::TilePreparer prep(s.network, s.mosaic);
    host::tiling::PreparedTile t;  // reused, as the producer's recycled batches are
    std::size_t i = 0;
    for (auto _ : state) {
        prep.prepare(s.tiles[i], i, t);
        benchmark::DoNotOptimize(t.image.data);
        i = (i + 97) % s.tiles.size();  // stride through the region so caches do not flatter the crop
    }
    set_counters(state);
    state.SetLabel(orientation == host::tiling::Orientation::kRoadAligned ? "road-aligned" : "north-up");
}
BENCHMARK(BM_PrepareTile)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

void BM_CropOnly(benchmark::State& state) {
    const Scene& s = scene(static_cast<host::tiling::Orientation>(state.range(0)));
    cv::Mat out;
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(host::tiling::crop_tile(s.mosaic, s.tiles[i].geometry, out));
        i = (i + 97) % s.tiles.size();
    }
    set_counters(state);
}
BENCHMARK(BM_CropOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond)->MeasureProcessCPUTime();

void BM_MaskOnly(benchmark::State& state) {
    const Scene& s = scene(static_cast<host::tiling::Orientation>(state.range(0)));
    cv::Mat mask;
    std::size_t i = 0;
    for (auto _ : state) {
        host::tiling::render_road_mask(s.network, s.tiles[i].geometry, {}, mask);
        benchmark::DoNotOptimize(mask.data);
        i = (i + 97) % s.tiles.size();
    }
    set_counters(state);
}
BENCHMARK(BM_MaskOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_FitOnly(benchmark::State& state) {
    const Scene& s = scene(static_cast<host::tiling::Orientation>(state.range(0)));
    std::size_t i = 0;
    for (auto _ : state) {
        const auto& t = s.tiles[i];
        benchmark::DoNotOptimize(host::tiling::fit_road_shape(s.network.roads[t.road], t));
        i = (i + 97) % s.tiles.size();
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FitOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
    // One thread: OpenCV would otherwise split each warpAffine over its TBB pool. Process CPU time (above)
    // would show any thread that still ran.
    cv::setNumThreads(1);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::AddCustomContext("opencv_threads", std::to_string(cv::getNumThreads()));
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
