#include "commands.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/lane_source.h"
#include "tools/pipeline/pipeline.h"
#include "tools/pipeline/progress.h"
#include "host/world/town_io.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace sio_cli {
namespace fs = std::filesystem;

namespace {

struct DemoArgs {
    std::string out = "sio-demo";
    uint64_t seed = 7;
    double length_km = 1.5;
    std::string weights;
    bool oracle = false;
};

int run_demo(const DemoArgs& a, const Global& g) {
    install_interrupt_handler();
    const fs::path out(a.out);
    ensure_writable_dir(out);
    const fs::path world = out / "world";
    if (!fs::exists(world / "world.json")) {
        std::fprintf(stderr, "demo: generating a procedural town (seed %llu, ~%.1f km of road) ...\n",
                     static_cast<unsigned long long>(a.seed), a.length_km);
        host::world::TownWriteConfig tc;
        tc.town.seed = a.seed;
        tc.town.target_road_length_m = a.length_km * 1000.0;
        const auto f = host::world::write_town(tc, world.string());
        std::fprintf(stderr, "demo: %.0f m of road, %d OSM ways; imagery rendered in %.1f s\n", f.road_length_m,
                     f.osm_ways, f.seconds_render);
    }
    RunConfig c;
    c.osm = (world / "roads.osm").string();
    c.imagery = (world / "imagery.tif").string();
    c.ground_truth = (world / "map.geojson").string();
    c.out = (out / "run").string();
    c.device = g.device;
    c.validation = g.validation;
    c.weights = a.weights.empty() ? shipped_weights() : a.weights;
    c.oracle = a.oracle || c.weights.empty();
    if (c.oracle && !a.oracle)
        std::fprintf(stderr,
                     "demo: no trained model is shipped in this build (models/sio-lite.safetensors): lane images "
                     "come from the ground truth, so the figures judge the mapper alone\n");
    const RunResult r = run_pipeline(c);
    if (r.interrupted) return kInterrupted;
    const nlohmann::json manifest = nlohmann::json::parse(read_file(out / "run" / "run.json"));
    const auto& m = manifest.at("metrics").at("map");
    // Rounded, not cut: the docs round the same figures (a cut printed 1.046 for a length ratio of 1.0467).
    auto fixed = [](const nlohmann::json& v, int decimals) {
        if (v.is_null()) return std::string("n/a");
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*f", decimals, v.get<double>());
        return std::string(buf);
    };
    auto pct = [&](const nlohmann::json& v) { return v.is_null() ? std::string("n/a") : fixed(v, 3) + " %"; };
    std::printf("sio-mapper demo: %zu lane lines (%.2f km) from %zu tiles (%s)\n", r.lanes, r.lane_length_m / 1000.0,
                r.tiles, c.oracle ? "ground-truth lane images" : "SIO-Net");
    std::printf("  C_m        %s\n", pct(m.at("coverage_pct")).c_str());
    for (const auto& acc : m.at("accuracy"))
        std::printf("  A_m(%.2f)  %s\n", acc.at("theta_m").get<double>(), pct(acc.at("accuracy_pct")).c_str());
    // Precision beside recall: a map that draws every line twice scores C_m as well as a clean one.
    if (m.contains("precision") && m["precision"].contains("total")) {
        const auto& p = m["precision"]["total"];
        std::printf("  edge precision %s, length ratio %s, fragmentation %s\n", pct(p.at("edge_precision_pct")).c_str(),
                    fixed(p.at("length_ratio"), 3).c_str(), fixed(p.at("fragmentation"), 3).c_str());
    }
    std::printf("  D_v        %s m\n", fixed(m.at("mean_vertex_distance_m"), 4).c_str());
    if (manifest.contains("result"))
        std::printf("  lanelets   %zu (map.osm), lane graph lanes.geojson\n",
                    manifest["result"].value("lanelets", size_t(0)));
    std::printf("report: %s\n", (out / "run" / "report.md").string().c_str());
    return kOk;
}

}  // namespace

Runner add_demo(CLI::App& app, const Global& global) {
    auto a = std::make_shared<DemoArgs>();
    app.add_option("--out", a->out, "Output folder (the town, the run, the report)");
    app.add_option("--seed", a->seed, "Seed of the procedural town");
    app.add_option("--length-km", a->length_km, "Road length of the town, km")->check(CLI::Range(0.2, 20.0));
    app.add_option("--weights", a->weights, "SIO-Net weights (default: the shipped model)");
    app.add_flag("--oracle", a->oracle, "Lane images from the ground truth (judges the mapper alone)");
    return [a, &global] { return run_demo(*a, global); };
}

}  // namespace sio_cli
