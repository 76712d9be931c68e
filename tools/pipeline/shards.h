#pragma once
// Shards of a region (`sio-mapper run --shard K/N`) and their merge (`sio-mapper merge`).
//
// A shard maps the tiles of a subset of the region's roads; everything else about the run is the region's: the
// local frame, the road network (so road masks see the neighbouring roads of other shards), the tile placement.
// Roads are split by area: the OSM ways (all pieces of a way stay together, because the mapper maps a way as one
// road) are placed at their length-weighted mean point and cut into N groups of equal road length. How they are
// cut is the layout (--shard-layout): `bisect` (the default) cuts the ways across the wider side of their extent
// where the road length splits as the shard counts do, and cuts each side again (recursive coordinate
// bisection), so a shard is about as wide as it is tall for any N and region shape; `hilbert` orders the ways
// along a Hilbert curve over the region and cuts that order (compact patches, but a shard may straddle a jump of
// the curve); `strips` orders west to east, which gives long thin shards when a wide region is cut into many
// (tests/tools/pipeline/shards_test.cpp measures the three). The layout is part of a shard's fingerprint. Each
// shard writes its roads' lanes before joining (`road_lanes.json`, exact doubles); the merge concatenates them
// in road order and runs the same join as a single run, so a merged map equals the map of one run over the
// whole region (tests/tools/cli_shard_test.sh compares them byte for byte). Stage inputs and outputs are files,
// so shards can run on different machines that see the same input paths.
#include "host/mapper/mapper.h"
#include "host/tiling/road_network.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace pipeline {

// How the roads are cut into shards of equal road length (see above).
enum class ShardLayout { bisect, hilbert, strips };

// "hilbert", "strips" or "bisect"; InputError otherwise.
ShardLayout parse_shard_layout(const std::string& text);
const char* shard_layout_name(ShardLayout layout);

struct ShardSpec {
    int index = -1;  // 0-based; -1: the whole region
    int count = 0;
    ShardLayout layout = ShardLayout::bisect;
    bool active() const { return count > 0; }
};

// Parses "K/N" (1 <= K <= N <= 4096, as users count); InputError otherwise. The layout is left at its default.
ShardSpec parse_shard(const std::string& text);

// The shard (0 .. count-1) of every road of the network, by area as described above.
std::vector<int> shard_of_roads(const host::tiling::RoadNetwork& net, int count,
                                ShardLayout layout = ShardLayout::bisect);

// The position (0 .. 4^order - 1) of cell (x, y), 0 <= x, y < 2^order, along the Hilbert curve of that order.
uint64_t hilbert_index(uint32_t x, uint32_t y, int order);

// The per-road lanes of a shard, exactly (doubles round-trip through JSON).
nlohmann::json lanes_to_json(const std::vector<host::mapper::MappedLane>& lanes);
// lanes_to_json(lanes).dump() written a lane at a time (a 300 km region's road_lanes.json is 40 MB of text, and
// its document ~4x that).
void write_lanes_json(const std::vector<host::mapper::MappedLane>& lanes, std::ostream& out);
std::vector<host::mapper::MappedLane> lanes_from_json(const nlohmann::json& j, const std::string& where);

// What a merge needs of its shard folders, checked: every folder a finished shard run (run.json with a shard,
// road_lanes.json), one fingerprint apart from the shard, every shard 1..N exactly once. InputError naming the
// folder otherwise.
struct ShardSet {
    nlohmann::json fingerprint;               // the shards' common fingerprint, shard member removed
    nlohmann::json mapping;                   // the first shard's mapping settings (threshold, mapper settings)
    std::string lane_source;                  // the first shard's lane source description
    std::vector<std::filesystem::path> dirs;  // ordered by shard index
    size_t tiles = 0, tiles_without_imagery = 0;
};
ShardSet read_shard_set(const std::vector<std::string>& dirs);

}  // namespace pipeline
