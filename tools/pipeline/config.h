#pragma once
// What a run is asked to do (RunConfig) and what it did (RunResult): the values every pipeline stage reads.
#include "host/lanelet/lanelet.h"
#include "host/mapper/mapper.h"
#include "shards.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pipeline {

struct RunConfig {
    std::string osm;                            // .osm, .osm.pbf, .osm.bz2, or GeoJSON roads (.geojson)
    std::string imagery;                        // GeoTIFF, slippy-tile folder, or an image with a world file
    std::string imagery_crs = "EPSG:4326";      // CRS of a world file
    bool aerial_lanes = false;                  // imagery is an aerial-lanes tile, georeferenced by its *_lanes.json
    std::optional<std::array<double, 4>> bbox;  // min_lon, min_lat, max_lon, max_lat
    std::vector<std::string> highway_classes;   // OSM highway values mapped; empty: host::osm::default_highway_classes
    std::string out;                            // output folder
    std::string weights;                        // SIO-Net safetensors ("" with oracle)
    std::string ground_truth;  // an HD map (GeoJSON, Lanelet2 .osm, Argoverse .json, Apollo .txt, .xodr)
    bool oracle = false;       // lane images from the ground truth instead of the network
    uint32_t batch = 8;
    bool fp16_weights = false;  // the network's weights stored as fp16 (GPU devices only)
    double stride_m = 8.0;
    bool north_up = false;
    float threshold = 0.5f;
    // Mapper settings as "key=value" (host::mapper::MapperConfig field names, e.g. cluster_eps_m=1.0). Like the
    // threshold they act on the lane images only, so they are no part of the run's fingerprint: a finished run
    // folder re-maps its saved lane images with new settings.
    std::vector<std::string> mapper_settings;
    bool left_hand_traffic = false;  // lanelets' driving directions (acts on the lines: not in the fingerprint)
    // Lanelet settings as "key=value" (host::lanelet::LaneletConfig field names, e.g. recentre_max_m=8): they act
    // on the lines, so a finished run folder rebuilds its lanelets with new ones.
    std::vector<std::string> lanelet_settings;
    ShardSpec shard;                        // --shard K/N: only the tiles of this shard's roads (shards.h)
    std::vector<std::string> merge_shards;  // `sio-mapper merge`: map from these shard folders, no inference
    std::string device;                     // Vulkan device choice
    bool validation = false;
    bool verbose = false;
};

// The process's peak resident memory so far (getrusage), MB.
double peak_rss_mb();

struct StageTime {
    std::string stage;
    double seconds = 0.0;
    size_t items = 0;
    double peak_rss_mb = pipeline::peak_rss_mb();  // at the stage's end (when the record is made): the peak so far
};

struct RunResult {
    size_t roads = 0, tiles = 0, tiles_without_imagery = 0, lanes = 0, lanelets = 0;
    host::lanelet::LaneletStats lanelet_stats;  // what build_lanelets did (report, run.json)
    double lane_length_m = 0.0;
    std::vector<StageTime> stages;
    bool interrupted = false;
};

// Applies "key=value" settings to a mapper config; InputError naming the setting for an unknown key or a bad value.
void apply_mapper_settings(const std::vector<std::string>& settings, host::mapper::MapperConfig& config);

// The mapper config of a run: its threshold and --mapper settings over the defaults.
host::mapper::MapperConfig mapper_config(const RunConfig& config);

// Applies "key=value" settings to a lanelet config, as apply_mapper_settings does (dead_end_u_turns takes 0 or 1).
void apply_lanelet_settings(const std::vector<std::string>& settings, host::lanelet::LaneletConfig& config);

// The lanelet config of a run: --left-hand-traffic and the --lanelet settings over the defaults; InputError for
// an unknown key or a configuration build_lanelets refuses (checked before any work).
host::lanelet::LaneletConfig lanelet_config(const RunConfig& config);

// The run configuration of a merge: the shards' inputs and settings (from their manifests), this output.
RunConfig merge_config(const ShardSet& shards, const std::vector<std::string>& dirs, const std::string& out);

}  // namespace pipeline
