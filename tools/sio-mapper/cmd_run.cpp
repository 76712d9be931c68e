#include "commands.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/lane_source.h"
#include "tools/pipeline/pipeline.h"
#include "tools/pipeline/progress.h"

#include <cstdio>

namespace sio_cli {
namespace {

// One line a stage on stderr: its time, items and the peak memory so far.
void print_stages(const RunResult& r) {
    for (const auto& s : r.stages)
        std::fprintf(stderr, "  %-12s %8.2f s  (%zu items, peak %.0f MB)\n", s.stage.c_str(), s.seconds, s.items,
                     s.peak_rss_mb);
}

int run(const RunConfig& c, const std::vector<double>& bbox, const std::string& shard, const std::string& layout) {
    RunConfig cfg = checked_run_config(c, bbox, shard, layout);
    install_interrupt_handler();
    const RunResult r = run_pipeline(cfg);
    print_stages(r);
    if (r.interrupted) {
        std::fprintf(stderr, "interrupted: finished batches are kept in %s; run the same command to resume\n",
                     cfg.out.c_str());
        return kInterrupted;
    }
    std::printf("roads %zu, tiles %zu (%zu without imagery), lanes %zu, %.1f km of lane lines\n", r.roads, r.tiles,
                r.tiles_without_imagery, r.lanes, r.lane_length_m / 1000.0);
    std::printf("map: %s/map.geojson, %s/map.osm (%zu lanelets), lane graph %s/lanes.geojson\n", cfg.out.c_str(),
                cfg.out.c_str(), r.lanelets, cfg.out.c_str());
    return kOk;
}

int merge(const std::vector<std::string>& dirs, const std::string& out, bool no_score) {
    install_interrupt_handler();
    const RunResult r = merge_shards(dirs, out, !no_score);
    print_stages(r);
    std::printf("merged %zu shards: roads %zu, tiles %zu (%zu without imagery), lanes %zu, %.1f km of lane lines\n",
                dirs.size(), r.roads, r.tiles, r.tiles_without_imagery, r.lanes, r.lane_length_m / 1000.0);
    std::printf("map: %s/map.geojson, %s/map.osm\n", out.c_str(), out.c_str());
    return kOk;
}

}  // namespace

Runner add_merge(CLI::App& app, const Global&) {
    auto dirs = std::make_shared<std::vector<std::string>>();
    auto out = std::make_shared<std::string>();
    app.add_option("shards", *dirs, "The folders of every shard of one run (run --shard K/N, K = 1..N)")->required();
    app.add_option("--out", *out, "Output folder of the merged map, report and metrics")->required();
    auto no_score = std::make_shared<bool>(false);
    app.add_flag("--no-score", *no_score,
                 "Do not score the merged map against the shards' ground truth (on a large region scoring costs more "
                 "than the merge itself)");
    app.footer("The shards' inputs (OSM, imagery, ground truth) are read again from the paths in their run.json.");
    return [dirs, out, no_score] { return merge(*dirs, *out, *no_score); };
}

void add_run_options(CLI::App& app, RunConfig& cfg, std::vector<double>& bbox, std::string& layout) {
    app.add_option("--osm", cfg.osm,
                   "roads: OpenStreetMap (.osm, .osm.pbf, .osm.bz2) or GeoJSON (.geojson, e.g. SpaceNet road labels)")
        ->required();
    app.add_option("--imagery", cfg.imagery, "GeoTIFF, slippy-tile folder z/x/y, or an image with a world file");
    app.add_option("--imagery-crs", cfg.imagery_crs, "CRS of a world file (EPSG code or PROJ string)");
    app.add_flag("--aerial-lanes", cfg.aerial_lanes,
                 "The imagery is an aerial-lanes tile (georeferenced by *_lanes.json)");
    app.add_option("--bbox", bbox, "Only roads inside min_lon,min_lat,max_lon,max_lat")->delimiter(',')->expected(4);
    app.add_option(
           "--highways", cfg.highway_classes,
           "OSM highway values to map, comma-separated (default: motorway, trunk, primary, secondary, tertiary, "
           "residential, unclassified and their _link ramps)")
        ->delimiter(',');
    app.add_option("--weights", cfg.weights,
                   "SIO-Net weights (safetensors); default: the shipped models/sio-lite.safetensors");
    app.add_option("--ground-truth", cfg.ground_truth, "An HD map to score against (and for --oracle)");
    app.add_flag("--oracle", cfg.oracle,
                 "Lane images from the ground truth instead of the network (judges the mapper)");
    app.add_option("--batch", cfg.batch, "Tiles per batch")->check(CLI::Range(1, 256));
    app.add_flag("--fp16-weights", cfg.fp16_weights,
                 "Store the network's weights as fp16 (GPU devices: half the weight memory)");
    app.add_option("--stride", cfg.stride_m, "Metres between tile centres along a road")->check(CLI::Range(0.5, 64.0));
    app.add_flag("--north-up", cfg.north_up, "North-up tiles instead of road-aligned ones");
    app.add_option("--threshold", cfg.threshold, "Lane probability threshold")->check(CLI::Range(0.0, 1.0));
    app.add_option(
        "--mapper", cfg.mapper_settings,
        "Mapper setting key=value, repeatable (cluster_eps_m, graph_eps_m, join_m, ...: docs/design/mapper.md); "
        "re-running a finished --out folder re-maps its lane images");
    app.add_option("--lanelet", cfg.lanelet_settings,
                   "Lanelet setting key=value, repeatable (reach_margin_m, recentre_max_m, u_turn_radius_m, ...: "
                   "docs/design/lanelet.md); re-running a finished --out folder rebuilds the lanelets");
    app.add_flag("--left-hand-traffic", cfg.left_hand_traffic,
                 "Lanelets drive on the left (UK, Japan, ...); re-running a finished --out folder rebuilds them");
    app.add_option(
        "--shard-layout", layout,
        "How the roads are cut into shards of equal road length: bisect (cut across the wider side, again "
        "and again: about square shards; the default), hilbert (along a Hilbert curve) or strips (west to east)");
}

RunConfig checked_run_config(const RunConfig& c, const std::vector<double>& bbox, const std::string& shard,
                             const std::string& layout) {
    RunConfig cfg = c;
    if (!shard.empty()) cfg.shard = parse_shard(shard);
    cfg.shard.layout = parse_shard_layout(layout);
    if (!bbox.empty()) {
        if (bbox.size() != 4 || bbox[0] >= bbox[2] || bbox[1] >= bbox[3])
            throw InputError("--bbox needs min_lon,min_lat,max_lon,max_lat with min < max");
        cfg.bbox = std::array<double, 4>{bbox[0], bbox[1], bbox[2], bbox[3]};
    }
    if (!cfg.oracle && cfg.weights.empty()) cfg.weights = shipped_weights();
    return cfg;
}

Runner add_run(CLI::App& app, const Global& global) {
    auto cfg = std::make_shared<RunConfig>();
    auto bbox = std::make_shared<std::vector<double>>();
    auto layout = std::make_shared<std::string>("bisect");
    add_run_options(app, *cfg, *bbox, *layout);
    app.add_option("--out", cfg->out, "Output folder (resumes a run found there)")->required();
    auto shard = std::make_shared<std::string>();
    app.add_option("--shard", *shard,
                   "Map only shard K of N (K/N, 1 <= K <= N): the region's roads cut into N parts of equal length "
                   "(--shard-layout); `sio-mapper merge` joins the shard folders; `sio-mapper plan` runs them all");
    return [cfg, bbox, shard, layout, &global] {
        cfg->device = global.device;
        cfg->validation = global.validation;
        return run(*cfg, *bbox, *shard, *layout);
    };
}

}  // namespace sio_cli
