#include "pipeline.h"

#include "files.h"
#include "lane_source.h"
#include "progress.h"
#include "report.h"
#include "road_mapper.h"
#include "run_folder.h"
#include "stages.h"
#include "viewer.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <set>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Timer {
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

// The region's part of the fingerprint: present only when roads outside the imagery were left out (that moves
// the frame's origin), so run folders of regions without such roads still resume.
json region_fingerprint(const Region& region) {
    const auto it = region.account.skipped.find("outside the imagery");
    if (it == region.account.skipped.end()) return nullptr;
    return {{"ways_outside_imagery_skipped", it->second}};
}

json roads_json(const RoadAccount& a) {
    return {{"ways_used", a.ways_used}, {"skipped", a.skipped}, {"lanes_from_class", a.lanes_from_class}};
}

void check_inputs(const RunConfig& c) {
    if (c.osm.empty()) throw InputError("no OSM file given (--osm)");
    if (c.imagery.empty() && !c.oracle) throw InputError("no imagery given (--imagery)");
    // A merge joins lanes its shards made: oracle shards needed the truth, the merge only to score.
    if (c.oracle && c.ground_truth.empty() && c.merge_shards.empty()) throw InputError("--oracle needs --ground-truth");
    if (c.batch == 0) throw InputError("--batch must be at least 1");
}

// The stages every composition ends with: road_lanes.json, join, exports, report, viewer, timings, manifest.
void finish(const RunConfig& c, const host::mapper::MapperConfig& mc, RunFolder& folder, const Region& region,
            RunInputs& inputs, std::vector<host::mapper::MappedLane> road_lanes, const std::string& lane_source,
            std::optional<size_t> lane_points, Timer t_map, RunResult& result) {
    write_file_atomic(folder.dir / "road_lanes.json", [&](std::ostream& out) { write_lanes_json(road_lanes, out); });
    const host::hdmap::Map map = build_lane_map(std::move(road_lanes), mc, region);
    for (const auto& b : map.boundaries) result.lane_length_m += b.length_m();
    result.lanes = map.boundaries.size();
    // Items: lane points (points/s; lanes/s is the lane count over the same seconds). A merge counts its lanes.
    result.stages.push_back({"mapper", t_map.seconds(), lane_points.value_or(result.lanes)});

    Timer t_lanelets;
    const host::hdmap::Map lanelets =
        build_lanelet_map(map, region, lanelet_config(c), c.shard.active(), &result.lanelet_stats);
    result.lanelets = lanelets.lanes.size();
    result.stages.push_back({"lanelets", t_lanelets.seconds(), result.lanelets});

    Timer t_exp;
    export_map(folder.dir, map, lanelets);
    result.stages.push_back({"export", t_exp.seconds(), result.lanes});
    // A shard maps part of the region but the ground truth covers all of it: the merge scores the map (scoring
    // each shard against the whole truth cost as much as scoring the region, 16 times over).
    Timer t_score;
    const host::hdmap::Map* truth = inputs.ground_truth && !c.shard.active() ? &*inputs.ground_truth : nullptr;
    host::eval::EdgeMatching matching;
    const ReportInputs ri{&c,          &result,         &map,      truth,    inputs.imagery.get(),
                          lane_source, &region.account, &lanelets, &matching};
    const Scores scores = score_run(c.out, ri);
    if (truth) result.stages.push_back({"score", t_score.seconds(), result.lanes});
    Timer t_report;
    write_report(c.out, ri, scores);
    result.stages.push_back({"report", t_report.seconds(), result.lanes});
    const json& metrics = scores.metrics;
    Timer t_viewer;
    write_viewer(folder.dir, {&region, &result, &map, &lanelets, truth, truth ? &matching : nullptr,
                              inputs.imagery.get(), metrics, lane_source});
    result.stages.push_back({"viewer", t_viewer.seconds(), result.lanes});
    json timings = json::array();
    for (const auto& s : result.stages)
        timings.push_back(
            {{"stage", s.stage}, {"seconds", s.seconds}, {"items", s.items}, {"peak_rss_mb", s.peak_rss_mb}});
    write_file_atomic(folder.dir / "timings.json", timings.dump(2));
    folder.manifest["roads"] = roads_json(region.account);
    finish_run_folder(folder, c, result, lane_source, metrics);
}

}  // namespace

RunResult run_region(const RunConfig& c) {
    check_inputs(c);
    const host::mapper::MapperConfig mc = mapper_config(c);  // bad --mapper settings are refused before any work
    lanelet_config(c);                                       // and bad --lanelet ones
    if (!c.oracle && c.weights.empty())
        throw InputError("no weights given (--weights) and no shipped model (models/sio-lite.safetensors)");
    RunResult result;
    Timer t_prep;
    auto imagery = open_run_imagery(c);
    const Region region = prepare_region(c, imagery.get());
    result.roads = region.roads;
    result.tiles = region.tiles.size();
    result.stages.push_back({"prepare", t_prep.seconds(), region.tiles.size()});
    RunInputs inputs = open_inputs(c, region, std::move(imagery));
    // The network is loaded (and the weights file checked) before anything is written.
    const std::unique_ptr<LaneSource> source =
        c.oracle ? make_oracle_source(*inputs.ground_truth)
                 : make_network_source(c.weights, c.batch, c.device, c.validation, c.fp16_weights);
    RunFolder folder = open_run_folder(c, region_fingerprint(region));

    // Roads are mapped while the rest are inferred (RoadMapper): the "mapper" stage is what is left after the last
    // batch.
    Timer t_inf;
    RoadMapper mapper(region, mc);
    bool complete = false;
    try {
        complete = infer_lane_images(region, inputs.imagery.get(), *source, folder.lanes_dir, c.batch,
                                     [&](const std::vector<BatchTile>& tiles) { mapper.add(tiles); });
    } catch (const ImageryReadError& e) {
        mark_imagery_read_failure(folder, e.what());
        throw;
    }
    result.stages.push_back({"lane images", t_inf.seconds(), region.tiles.size()});
    if (!complete) {
        result.interrupted = true;
        return result;
    }
    Timer t_map;
    auto road_lanes = mapper.finish();
    result.tiles_without_imagery = mapper.tiles_without_imagery();
    const size_t lane_points = mapper.lane_points();
    finish(c, mc, folder, region, inputs, std::move(road_lanes), source->describe(), lane_points, t_map, result);
    return result;
}

namespace {

// A shard folder that a run is still writing (a retry, a resume) is refused, not read half-done: every shard's run
// lock is held while the merge reads it.
// A folder given twice is locked once (read_shard_set then names the repeat).
std::vector<RunLock> lock_shards(const std::vector<std::string>& dirs) {
    std::vector<RunLock> locks;
    std::set<fs::path> locked;
    for (const std::string& d : dirs) {
        std::error_code ec;
        const fs::path key = fs::weakly_canonical(d, ec);
        if (!fs::exists(fs::path(d) / "run.json") || !locked.insert(ec ? fs::path(d) : key).second) continue;
        locks.emplace_back(d, "wait for the shard's run to end, then merge");
    }
    return locks;
}

RunResult merge_locked(const RunConfig& c, const ShardSet& shards) {
    check_inputs(c);
    const host::mapper::MapperConfig mc = mapper_config(c);
    lanelet_config(c);
    RunResult result;
    Timer t_prep;
    auto imagery = open_run_imagery(c);
    const Region region = prepare_region(c, imagery.get());
    result.roads = region.roads;
    result.stages.push_back({"prepare", t_prep.seconds(), region.tiles.size()});
    RunInputs inputs = open_inputs(c, region, std::move(imagery));
    const std::string lane_source =
        "merged from " + std::to_string(c.merge_shards.size()) + " shards (" + shards.lane_source + ")";
    RunFolder folder = open_run_folder(c, region_fingerprint(region));

    Timer t_map;
    auto road_lanes = read_shard_lanes(shards);
    result.tiles = shards.tiles;
    result.tiles_without_imagery = shards.tiles_without_imagery;
    finish(c, mc, folder, region, inputs, std::move(road_lanes), lane_source, std::nullopt, t_map, result);
    return result;
}

}  // namespace

RunResult merge_region(const RunConfig& c) {
    const std::vector<RunLock> locks = lock_shards(c.merge_shards);
    return merge_locked(c, read_shard_set(c.merge_shards));
}

RunResult merge_shards(const std::vector<std::string>& dirs, const std::string& out, bool score) {
    const std::vector<RunLock> locks = lock_shards(dirs);
    const ShardSet shards = read_shard_set(dirs);
    RunConfig c = merge_config(shards, dirs, out);
    if (!score) c.ground_truth.clear();
    return merge_locked(c, shards);
}

RunResult run_pipeline(const RunConfig& c) { return c.merge_shards.empty() ? run_region(c) : merge_region(c); }

}  // namespace pipeline
