#include "run_folder.h"

#include "files.h"

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The settings that decide the map: a resumed run must have the same, or its batches would mix two runs.
json fingerprint(const RunConfig& c) {
    auto file_id = [](const std::string& p) -> json {
        if (p.empty()) return nullptr;
        std::error_code ec;
        const auto size = fs::is_directory(p, ec) ? 0 : fs::file_size(p, ec);
        const uintmax_t bytes = ec ? 0 : size;
        // Canonical, so that ../shared/x and /work/shared/x name the same input.
        std::error_code ec_path;
        const fs::path canonical = fs::weakly_canonical(fs::absolute(p), ec_path);
        return {{"path", (ec_path ? fs::absolute(p) : canonical).string()}, {"bytes", bytes}};
    };
    json bbox = nullptr;
    if (c.bbox) bbox = {(*c.bbox)[0], (*c.bbox)[1], (*c.bbox)[2], (*c.bbox)[3]};
    return {{"osm", file_id(c.osm)},          {"imagery", file_id(c.imagery)}, {"imagery_crs", c.imagery_crs},
            {"aerial_lanes", c.aerial_lanes}, {"bbox", bbox},                  {"weights", file_id(c.weights)},
            {"ground_truth", file_id(c.ground_truth)}, {"oracle", c.oracle},  {"batch", c.batch},
            {"stride_m", c.stride_m},         {"north_up", c.north_up}};
}

}  // namespace

json fingerprint_of(const RunConfig& c) {
    json fp = fingerprint(c);
    // fp16 weights change the lane images a little; the key is there only when set, so run folders made before
    // the option existed still resume.
    if (c.fp16_weights) fp["fp16_weights"] = true;
    if (!c.highway_classes.empty()) fp["highway_classes"] = c.highway_classes;  // only when set: old folders resume
    if (c.shard.active()) fp["shard"] = {c.shard.index, c.shard.count};
    if (!c.merge_shards.empty()) {
        json from = json::array();
        for (const auto& d : c.merge_shards) from.push_back(fs::weakly_canonical(fs::absolute(d)).string());
        fp["merged_from"] = from;
    }
    return fp;
}

RunFolder open_run_folder(const RunConfig& c, const json& region_key) {
    RunFolder f;
    f.dir = c.out;
    f.lanes_dir = f.dir / "lanes";
    f.manifest_path = f.dir / "run.json";
    ensure_writable_dir(f.dir);
    ensure_writable_dir(f.lanes_dir);
    json fp = fingerprint_of(c);
    if (!region_key.is_null()) fp["region"] = region_key;
    f.manifest = {{"tool", "sio-mapper run"}, {"fingerprint", fp}, {"stages", json::object()}};
    if (fs::exists(f.manifest_path)) {
        json old;
        try {
            old = json::parse(read_file(f.manifest_path));
        } catch (const json::exception&) {
            throw InputError(f.manifest_path.string() + ": unreadable run manifest; use an empty output folder");
        }
        if (old.value("fingerprint", json()) != fp)
            throw InputError(f.dir.string() + ": holds a run with other inputs or settings; use another --out folder");
        f.manifest = old;
    }
    write_file_atomic(f.manifest_path, f.manifest.dump(2));
    return f;
}

void finish_run_folder(RunFolder& f, const RunConfig& c, const RunResult& r, const std::string& lane_source,
                       const json& metrics) {
    f.manifest["stages"] = {{"lanes", "done"}, {"map", "done"}};
    f.manifest["result"] = {{"roads", r.roads}, {"tiles", r.tiles}, {"tiles_without_imagery", r.tiles_without_imagery},
                            {"lanes", r.lanes}, {"lane_length_m", r.lane_length_m}, {"lanelets", r.lanelets},
                            {"lane_source", lane_source}};
    f.manifest["mapping"] = {{"threshold", c.threshold}, {"mapper_settings", c.mapper_settings}};
    if (c.left_hand_traffic) f.manifest["mapping"]["left_hand_traffic"] = true;  // only when set: shard sets stay comparable
    if (!metrics.is_null()) f.manifest["metrics"] = metrics;
    write_file_atomic(f.manifest_path, f.manifest.dump(2));
}

}  // namespace pipeline
