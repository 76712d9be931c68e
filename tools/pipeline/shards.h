#pragma once
// Shards of a region (`sio-mapper run --shard K/N`) and their merge (`sio-mapper merge`).
//
// A shard maps the tiles of a subset of the region's roads; everything else about the run is the region's: the
// local frame, the road network (so road masks see the neighbouring roads of other shards), the tile placement.
// Roads are split by area: ordered west to east by the length-weighted mean x of each OSM way (all pieces of a
// way stay together, because the mapper maps a way as one road), and cut into N runs of equal road length. Each
// shard writes its roads' lanes before joining (`road_lanes.json`, exact doubles); the merge concatenates them
// in road order and runs the same join as a single run, so a merged map equals the map of one run over the
// whole region (tests/tools/cli_shard_test.sh compares them byte for byte). Stage inputs and outputs are files,
// so shards can run on different machines that see the same input paths.
#include "host/mapper/mapper.h"
#include "host/tiling/road_network.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pipeline {

struct ShardSpec {
    int index = -1;  // 0-based; -1: the whole region
    int count = 0;
    bool active() const { return count > 0; }
};

// Parses "K/N" (1 <= K <= N <= 4096, as users count); InputError otherwise.
ShardSpec parse_shard(const std::string& text);

// The shard (0 .. count-1) of every road of the network, by area as described above.
std::vector<int> shard_of_roads(const host::tiling::RoadNetwork& net, int count);

// The per-road lanes of a shard, exactly (doubles round-trip through JSON).
nlohmann::json lanes_to_json(const std::vector<host::mapper::MappedLane>& lanes);
std::vector<host::mapper::MappedLane> lanes_from_json(const nlohmann::json& j, const std::string& where);

// What a merge needs of its shard folders, checked: every folder a finished shard run (run.json with a shard,
// road_lanes.json), one fingerprint apart from the shard, every shard 1..N exactly once. InputError naming the
// folder otherwise.
struct ShardSet {
    nlohmann::json fingerprint;  // the shards' common fingerprint, shard member removed
    nlohmann::json mapping;      // the first shard's mapping settings (threshold, mapper settings)
    std::string lane_source;     // the first shard's lane source description
    std::vector<std::filesystem::path> dirs;  // ordered by shard index
    size_t tiles = 0, tiles_without_imagery = 0;
};
ShardSet read_shard_set(const std::vector<std::string>& dirs);

}  // namespace pipeline
