#include "host/world/town_io.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/hdmap/io.h"

namespace host::world {

namespace {
double since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

TownFiles write_town(const TownWriteConfig& cfg_in, const std::string& dir) {
    TownWriteConfig cfg = cfg_in;
    if (cfg.scene.seed == 0) cfg.scene.seed = hash_seed(cfg.town.seed, {301});
    if (cfg.osm.seed == 0) cfg.osm.seed = hash_seed(cfg.town.seed, {302});
    std::filesystem::create_directories(dir);
    TownFiles f;
    const auto t0 = std::chrono::steady_clock::now();
    const Town town = generate_town(cfg.town);
    const Scene scene = build_scene(town.map, cfg.scene, town.extra_surface);
    const SimulatedOsm osm = simulate_osm(town.roads, town.junctions, cfg.osm);
    f.seconds_generate = since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    const AerialRenderer renderer(scene, cfg.scene.seed);
    const RenderedMosaic mosaic = render_mosaic(renderer, scene.lo_local.array() - cfg.margin_m,
                                                scene.hi_local.array() + cfg.margin_m, cfg.mosaic);
    f.seconds_render = since(t1);
    const auto t2 = std::chrono::steady_clock::now();
    f.map_geojson = dir + "/map.geojson";
    f.roads_osm = dir + "/roads.osm";
    f.imagery_tif = dir + "/imagery.tif";
    f.world_json = dir + "/world.json";
    hdmap::write_geojson(town.map, f.map_geojson);
    const geo::LocalFrame frame(cfg.town.origin);
    write_osm_xml(
        osm, [&](const Eigen::Vector2d& p) { return frame.to_wgs84(p); },
        "simulated OpenStreetMap of a procedural town (sio-world, seed " + std::to_string(cfg.town.seed) +
            "): centre lines with simulated mapping error, not real OSM data",
        f.roads_osm);
    write_mosaic_geotiff(mosaic, town.map.crs, f.imagery_tif, cfg.jpeg_quality);
    f.seconds_write = since(t2);
    f.road_length_m = town.road_length_m();
    f.osm_ways = static_cast<int>(osm.ways.size());

    nlohmann::json j;
    j["generator"] = "sio-world town";
    j["seed"] = cfg.town.seed;
    j["scene_seed"] = cfg.scene.seed;
    j["osm_seed"] = cfg.osm.seed;
    j["origin"] = {{"lat_deg", cfg.town.origin.lat_deg}, {"lon_deg", cfg.town.origin.lon_deg}};
    j["crs"] = town.map.crs.proj_string();
    j["target_road_length_m"] = cfg.town.target_road_length_m;
    if (cfg.town.county_town_m > 0)
        j["county"] = {{"town_road_length_m", cfg.town.county_town_m}, {"gap_m", cfg.town.county_gap_m}};
    j["road_length_m"] = f.road_length_m;
    j["counts"] = {{"roads", town.roads.size()},          {"junctions", town.junctions.size()},
                   {"lanes", town.map.lanes.size()},      {"boundaries", town.map.boundaries.size()},
                   {"osm_ways", osm.ways.size()},         {"osm_nodes", osm.nodes.size()},
                   {"vehicles", scene.vehicles.size()},   {"trees", scene.trees.size()},
                   {"buildings", scene.buildings.size()}, {"distractor_marks", scene.distractors.size()}};
    j["osm_error"] = {{"offset_min_m", cfg.osm.offset_min_m},
                      {"offset_max_m", cfg.osm.offset_max_m},
                      {"shift_max_m", cfg.osm.shift_max_m},
                      {"shift_m", {osm.shift_m.x(), osm.shift_m.y()}},
                      {"way_offset_median_m", cfg.osm.way_offset_median_m},
                      {"way_offset_p90_m", cfg.osm.way_offset_p90_m},
                      {"drift_sigma_median_m", cfg.osm.drift_sigma_median_m},
                      {"drift_sigma_p90_m", cfg.osm.drift_sigma_p90_m},
                      {"drift_correlation_m", cfg.osm.drift_correlation_m},
                      {"simplify_min_m", cfg.osm.simplify_min_m},
                      {"simplify_max_m", cfg.osm.simplify_max_m},
                      {"max_node_spacing_m", cfg.osm.max_node_spacing_m}};
    j["imagery"] = {{"file", "imagery.tif"},
                    {"gsd_m_per_px", mosaic.gsd_m_per_px},
                    {"width_px", mosaic.rgb.cols},
                    {"height_px", mosaic.rgb.rows},
                    {"top_left_local", {mosaic.top_left_local.x(), mosaic.top_left_local.y()}},
                    {"jpeg_quality", cfg.jpeg_quality}};
    j["files"] = {{"ground_truth", "map.geojson"}, {"osm", "roads.osm"}, {"imagery", "imagery.tif"}};
    j["seconds"] = {{"generate", f.seconds_generate}, {"render", f.seconds_render}, {"write", f.seconds_write}};
    std::ofstream(f.world_json) << j.dump(2) << "\n";
    return f;
}

}  // namespace host::world
