#include "pipeline.h"

#include "files.h"
#include "inputs.h"
#include "lane_source.h"
#include "progress.h"
#include "report.h"
#include "host/hdmap/io.h"
#include "host/mapper/mapper.h"
#include "host/osm/geojson.h"
#include "host/osm/osm.h"
#include "host/tiling/raster.h"
#include "host/tiling/tiles.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <map>
#include <algorithm>

namespace sio_cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr uint32_t kMagic = 0x4c4f4953;  // "SIOL"
constexpr int kTile = 256;

struct Timer {
    std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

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

json fingerprint_of(const RunConfig& c) {
    json fp = fingerprint(c);
    // fp16 weights change the lane images a little; the key is there only when set, so run folders made before
    // the option existed still resume.
    if (c.fp16_weights) fp["fp16_weights"] = true;
    if (c.shard.active()) fp["shard"] = {c.shard.index, c.shard.count};
    if (!c.merge_shards.empty()) {
        json from = json::array();
        for (const auto& d : c.merge_shards) from.push_back(fs::weakly_canonical(fs::absolute(d)).string());
        fp["merged_from"] = from;
    }
    return fp;
}

// One batch file: magic, tile count, then per tile its index, a has-imagery flag and, if set, 3 x 256 x 256 bytes.
void write_batch(const fs::path& path, const std::vector<uint32_t>& index, const std::vector<uint8_t>& present,
                 const std::vector<uint8_t>& probs) {
    std::string bytes;
    auto put32 = [&](uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
    put32(kMagic);
    put32(static_cast<uint32_t>(index.size()));
    size_t k = 0;
    const size_t per = size_t(3) * kTile * kTile;
    for (size_t i = 0; i < index.size(); ++i) {
        put32(index[i]);
        bytes.push_back(static_cast<char>(present[i]));
        if (present[i]) {
            bytes.append(reinterpret_cast<const char*>(probs.data() + k * per), per);
            ++k;
        }
    }
    write_file_atomic(path, bytes);
}

struct BatchTile {
    uint32_t index = 0;
    bool present = false;
    std::vector<uint8_t> probs;
};

std::vector<BatchTile> read_batch(const fs::path& path) {
    const std::string b = read_file(path);
    size_t at = 0;
    auto get32 = [&]() {
        if (at + 4 > b.size()) throw InputError(path.string() + ": truncated batch file");
        uint32_t v;
        std::memcpy(&v, b.data() + at, 4);
        at += 4;
        return v;
    };
    if (get32() != kMagic) throw InputError(path.string() + ": not a lane-image batch file");
    const uint32_t n = get32();
    const size_t per = size_t(3) * kTile * kTile;
    std::vector<BatchTile> out(n);
    for (auto& t : out) {
        t.index = get32();
        if (at >= b.size()) throw InputError(path.string() + ": truncated batch file");
        t.present = b[at++] != 0;
        if (t.present) {
            if (at + per > b.size()) throw InputError(path.string() + ": truncated batch file");
            t.probs.assign(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + per));
            at += per;
        }
    }
    return out;
}

host::hdmap::BoundaryType boundary_type(int lane_class) {
    switch (lane_class) {
        case 0: return host::hdmap::BoundaryType::kWhiteBroken;
        case 1: return host::hdmap::BoundaryType::kWhiteSolid;
        default: return host::hdmap::BoundaryType::kYellowSolid;
    }
}

}  // namespace

void apply_mapper_settings(const std::vector<std::string>& settings, host::mapper::MapperConfig& m) {
    const std::map<std::string, double*> reals = {
        {"cluster_eps_m", &m.cluster_eps_m}, {"graph_eps_m", &m.graph_eps_m},   {"vertex_merge_m", &m.vertex_merge_m},
        {"cover_m", &m.cover_m},             {"branch_eps_m", &m.branch_eps_m}, {"min_lane_length_m", &m.min_lane_length_m},
        {"join_m", &m.join_m},               {"join_angle_rad", &m.join_angle_rad}, {"kink_window_m", &m.kink_window_m},
        {"kink_turn_rad", &m.kink_turn_rad}};
    const std::map<std::string, int*> ints = {{"cluster_min_pts", &m.cluster_min_pts},
                                              {"graph_min_pts", &m.graph_min_pts},
                                              {"max_branch_rounds", &m.max_branch_rounds},
                                              {"min_lane_points", &m.min_lane_points}};
    for (const std::string& kv : settings) {
        const size_t eq = kv.find('=');
        const std::string key = kv.substr(0, eq), value = eq == std::string::npos ? "" : kv.substr(eq + 1);
        char* end = nullptr;
        const double v = std::strtod(value.c_str(), &end);
        if (value.empty() || *end != '\0' || !std::isfinite(v) || v < 0)
            throw InputError("--mapper " + kv + ": expected key=value with a number >= 0");
        if (auto r = reals.find(key); r != reals.end()) *r->second = v;
        else if (auto i = ints.find(key); i != ints.end() && v == std::floor(v)) *i->second = static_cast<int>(v);
        else {
            std::string known;
            for (const auto& [k, _] : reals) known += " " + k;
            for (const auto& [k, _] : ints) known += " " + k;
            throw InputError("--mapper " + kv + ": unknown key or not an integer (keys:" + known + ")");
        }
    }
}

RunConfig merge_config(const ShardSet& set, const std::vector<std::string>& dirs, const std::string& out) {
    const json& fp = set.fingerprint;
    const auto path = [&](const char* key) { return fp.value(key, json()).is_object() ? fp[key].value("path", "") : std::string(); };
    RunConfig c;
    c.osm = path("osm");
    c.imagery = path("imagery");
    c.weights = path("weights");
    c.ground_truth = path("ground_truth");
    c.imagery_crs = fp.value("imagery_crs", c.imagery_crs);
    c.aerial_lanes = fp.value("aerial_lanes", false);
    c.oracle = fp.value("oracle", false);
    c.batch = fp.value("batch", c.batch);
    c.fp16_weights = fp.value("fp16_weights", false);
    c.stride_m = fp.value("stride_m", c.stride_m);
    c.north_up = fp.value("north_up", false);
    if (fp.value("bbox", json()).is_array()) c.bbox = fp["bbox"].get<std::array<double, 4>>();
    c.threshold = set.mapping.value("threshold", c.threshold);
    c.mapper_settings = set.mapping.value("mapper_settings", std::vector<std::string>{});
    c.merge_shards = dirs;
    c.out = out;
    return c;
}

RunResult run_pipeline(const RunConfig& c) {
    RunResult result;
    host::mapper::MapperConfig mc;
    mc.threshold = c.threshold;
    apply_mapper_settings(c.mapper_settings, mc);
    if (c.osm.empty()) throw InputError("no OSM file given (--osm)");
    if (c.imagery.empty() && !c.oracle) throw InputError("no imagery given (--imagery)");
    if (c.oracle && c.ground_truth.empty()) throw InputError("--oracle needs --ground-truth");
    const bool merging = !c.merge_shards.empty();
    if (!c.oracle && c.weights.empty() && !merging)
        throw InputError("no weights given (--weights) and no shipped model (models/sio-lite.safetensors)");
    std::optional<ShardSet> shards;
    if (merging) shards = read_shard_set(c.merge_shards);
    if (c.batch == 0) throw InputError("--batch must be at least 1");
    // Stage 1: roads and tiles.
    Timer t_prep;
    host::osm::ReadOptions ro;
    if (c.bbox) ro.bbox = host::osm::BBox{(*c.bbox)[1], (*c.bbox)[0], (*c.bbox)[3], (*c.bbox)[2]};
    host::osm::RoadSet roads;
    try {
        roads = host::osm::read_any_roads(c.osm, ro);
    } catch (const host::osm::Error& e) {
        throw InputError(e.what());
    }
    std::vector<host::geo::LatLon> all;
    for (const auto& r : roads.roads) all.insert(all.end(), r.geometry.begin(), r.geometry.end());
    double lat0 = 1e9, lat1 = -1e9, lon0 = 1e9, lon1 = -1e9;
    for (const auto& p : all) lat0 = std::min(lat0, p.lat_deg), lat1 = std::max(lat1, p.lat_deg), lon0 = std::min(lon0, p.lon_deg), lon1 = std::max(lon1, p.lon_deg);
    const host::geo::LatLon origin{(lat0 + lat1) / 2, (lon0 + lon1) / 2};
    const host::geo::LocalFrame frame(origin);
    const host::tiling::RoadNetwork net = host::tiling::make_road_network(roads.roads, frame, {});
    host::tiling::TilingConfig tc;
    tc.stride_m = c.stride_m;
    tc.orientation = c.north_up ? host::tiling::Orientation::kNorthUp : host::tiling::Orientation::kRoadAligned;
    std::vector<host::tiling::TileSpec> tiles = host::tiling::place_tiles(net, tc);
    result.roads = net.roads.size();
    if (c.shard.active()) {
        // The region's roads, frame and tiles; this shard keeps the tiles of its own roads.
        const std::vector<int> shard = shard_of_roads(net, c.shard.count);
        std::erase_if(tiles, [&](const host::tiling::TileSpec& t) { return shard[t.road] != c.shard.index; });
        result.roads = static_cast<size_t>(std::count(shard.begin(), shard.end(), c.shard.index));
        if (tiles.empty())
            throw InputError("--shard " + std::to_string(c.shard.index + 1) + "/" + std::to_string(c.shard.count) +
                             ": no roads of " + c.osm + " fall into this shard; use fewer shards");
    }
    result.tiles = tiles.size();
    if (tiles.empty()) throw InputError(c.osm + ": no tiles: the region has no roads to map");
    result.stages.push_back({"prepare", t_prep.seconds(), tiles.size()});

    std::optional<host::hdmap::Map> gt;
    if (!c.ground_truth.empty()) gt = read_any_map(c.ground_truth, origin);
    std::unique_ptr<host::imagery::ImagerySource> imagery;
    if (!c.imagery.empty()) {
        imagery = open_imagery(c.imagery, c.imagery_crs, c.aerial_lanes);
        const auto b = imagery->bounds_wgs84();
        if (b.max_lat_deg < lat0 || b.min_lat_deg > lat1 || b.max_lon_deg < lon0 || b.min_lon_deg > lon1)
            throw InputError(c.imagery + ": the imagery does not cover the OSM region (roads span lat " +
                             std::to_string(lat0) + ".." + std::to_string(lat1) + ", lon " + std::to_string(lon0) + ".." +
                             std::to_string(lon1) + ")");
    }
    // Load the network (and check the weights file) before anything is written.
    std::unique_ptr<LaneSource> source;
    if (!merging) source = c.oracle ? make_oracle_source(*gt) : make_network_source(c.weights, c.batch, c.device, c.validation, c.fp16_weights);
    const std::string lane_source = merging ? "merged from " + std::to_string(c.merge_shards.size()) + " shards (" +
                                                  shards->lane_source + ")"
                                            : source->describe();

    const fs::path out(c.out);
    ensure_writable_dir(out);
    ensure_writable_dir(out / "lanes");

    // The manifest: refuse to mix batches of a run with other inputs or settings.
    const json fp = fingerprint_of(c);
    const fs::path manifest_path = out / "run.json";
    json manifest = {{"tool", "sio-mapper run"}, {"fingerprint", fp}, {"stages", json::object()}};
    if (fs::exists(manifest_path)) {
        json old;
        try {
            old = json::parse(read_file(manifest_path));
        } catch (const json::exception&) {
            throw InputError(manifest_path.string() + ": unreadable run manifest; use an empty output folder");
        }
        if (old.value("fingerprint", json()) != fp)
            throw InputError(out.string() + ": holds a run with other inputs or settings; use another --out folder");
        manifest = old;
    }
    write_file_atomic(manifest_path, manifest.dump(2));

    // Stage 2: lane images, batch by batch; a batch whose file exists is done.
    Timer t_inf;
    const size_t nb = (tiles.size() + c.batch - 1) / c.batch;
    size_t done = 0;
    for (size_t b = 0; b < nb; ++b) done += fs::exists(out / "lanes" / ("b" + std::to_string(1000000 + b).substr(1) + ".bin"));
    host::tiling::MaskConfig mask_cfg;
    if (!merging) {  // a merge maps the shards' lanes: no lane images of its own
        Progress bar("lanes", tiles.size());
        bar.advance(std::min(tiles.size(), done * c.batch));
        for (size_t b = 0; b < nb && !interrupted(); ++b) {
            const fs::path path = out / "lanes" / ("b" + std::to_string(1000000 + b).substr(1) + ".bin");
            if (fs::exists(path)) continue;
            std::vector<uint32_t> index;
            std::vector<uint8_t> present;
            std::vector<TileInput> inputs;
            for (size_t i = b * c.batch; i < std::min(tiles.size(), (b + 1) * c.batch); ++i) {
                const auto& spec = tiles[i];
                index.push_back(static_cast<uint32_t>(i));
                TileInput in;
                in.geometry = spec.geometry;
                bool ok = true;
                if (imagery) {
                    const auto r = imagery->read_tile(frame, spec.geometry);
                    ok = r.image.has_value();
                    if (ok) {
                        const cv::Mat mask = host::tiling::render_road_mask(net, spec.geometry, mask_cfg);
                        cv::Mat img = *r.image;
                        in.rgb.assign(size_t(kTile) * kTile * 3, 0);
                        for (int y = 0; y < kTile; ++y)
                            for (int x = 0; x < kTile; ++x)
                                if (mask.at<uint8_t>(y, x))
                                    for (int ch = 0; ch < 3; ++ch) in.rgb[(size_t(y) * kTile + x) * 3 + ch] = img.at<cv::Vec3b>(y, x)[ch];
                    }
                }
                const auto fit = host::tiling::fit_road_shape(net.roads[spec.road], spec);
                for (int k = 0; k < 3; ++k) in.coeffs[k] = static_cast<float>(fit.coeffs[k]);
                present.push_back(ok ? 1 : 0);
                if (ok) inputs.push_back(std::move(in));
                else ++result.tiles_without_imagery;
            }
            std::vector<uint8_t> probs;
            source->infer(inputs, probs);
            write_batch(path, index, present, probs);
            bar.advance(index.size());
        }
    }
    if (!merging) result.stages.push_back({"lane images", t_inf.seconds(), tiles.size()});
    if (interrupted()) {
        result.interrupted = true;
        return result;
    }

    // Stage 3: the mapper over every lane image, read back from the batch files (so a resumed run maps exactly
    // what a fresh one would).
    Timer t_read;
    std::vector<host::mapper::LaneImage> images;
    size_t lane_points = 0;  // the mapper's input points (from map_roads)
    result.tiles_without_imagery = 0;
    for (size_t b = 0; b < nb && !merging; ++b) {
        for (auto& t : read_batch(out / "lanes" / ("b" + std::to_string(1000000 + b).substr(1) + ".bin"))) {
            if (!t.present) {
                ++result.tiles_without_imagery;
                continue;
            }
            host::mapper::LaneImage li;
            li.width = li.height = kTile;
            li.prob.resize(t.probs.size());
            for (size_t k = 0; k < t.probs.size(); ++k) li.prob[k] = t.probs[k] / 255.0f;
            li.geometry = tiles[t.index].geometry;
            li.road_id = net.roads[tiles[t.index].road].way_id;
            images.push_back(std::move(li));
        }
    }
    if (!merging) result.stages.push_back({"read lane images", t_read.seconds(), images.size()});
    // Each road's lanes (the shard's part of a region; kept so that shards merge exactly), then joined.
    Timer t_map;
    std::vector<host::mapper::MappedLane> road_lanes;
    if (merging) {
        for (const fs::path& dir : shards->dirs) {
            const fs::path p = dir / "road_lanes.json";
            json j;
            try {
                j = json::parse(read_file(p));
            } catch (const json::exception&) {
                throw InputError(p.string() + ": unreadable lane list (truncated or corrupt?)");
            }
            for (auto& l : lanes_from_json(j, p.string())) road_lanes.push_back(std::move(l));
        }
        // A road lies wholly in one shard: ordering by road id restores the single run's order.
        std::stable_sort(road_lanes.begin(), road_lanes.end(),
                         [](const host::mapper::MappedLane& a, const host::mapper::MappedLane& b) { return a.road_id < b.road_id; });
        result.tiles = shards->tiles;
        result.tiles_without_imagery = shards->tiles_without_imagery;
    } else {
        road_lanes = host::mapper::map_roads(images, mc, &lane_points);
    }
    write_file_atomic(out / "road_lanes.json", lanes_to_json(road_lanes).dump());
    const auto lanes = host::mapper::join_lanes(std::move(road_lanes), mc);
    host::hdmap::Map map;
    map.crs = frame.crs();
    map.source_crs = "sio-mapper local frame";
    for (size_t i = 0; i < lanes.size(); ++i) {
        host::hdmap::Boundary bd;
        bd.source_id = "lane-" + std::to_string(i);
        bd.road_id = std::to_string(lanes[i].road_id);
        bd.type = boundary_type(lanes[i].lane_class);
        bd.confidence = lanes[i].confidence;
        bd.points_local = lanes[i].points_local;
        result.lane_length_m += bd.length_m();
        map.boundaries.push_back(std::move(bd));
    }
    result.lanes = lanes.size();
    // Items: lane points (points/s; lanes/s is the lane count over the same seconds). A merge counts its lanes.
    result.stages.push_back({"mapper", t_map.seconds(), merging ? lanes.size() : lane_points});

    // Stage 4: exports.
    Timer t_exp;
    write_file_atomic(out / "map.geojson", host::hdmap::to_geojson(map));
    write_file_atomic(out / "map.osm", host::hdmap::to_lanelet2(map));
    ReportInputs ri{&c, &result, &map, gt ? &*gt : nullptr, imagery.get(), lane_source};
    const json metrics = write_report(c.out, ri);
    result.stages.push_back({"export + report", t_exp.seconds(), lanes.size()});
    json timings = json::array();
    for (const auto& s : result.stages) timings.push_back({{"stage", s.stage}, {"seconds", s.seconds}, {"items", s.items}});
    write_file_atomic(out / "timings.json", timings.dump(2));
    manifest["stages"] = {{"lanes", "done"}, {"map", "done"}};
    manifest["result"] = {{"roads", result.roads}, {"tiles", result.tiles}, {"tiles_without_imagery", result.tiles_without_imagery},
                          {"lanes", result.lanes}, {"lane_length_m", result.lane_length_m},
                          {"lane_source", lane_source}};
    manifest["mapping"] = {{"threshold", c.threshold}, {"mapper_settings", c.mapper_settings}};
    if (!metrics.is_null()) manifest["metrics"] = metrics;
    write_file_atomic(manifest_path, manifest.dump(2));
    return result;
}

}  // namespace sio_cli
