#pragma once
// The stages of a run, each a function of plain values, so that `run`, `merge` and other runners (a scheduler's
// task, a test) compose them (pipeline.h):
//   open_run_imagery   the imagery source
//   prepare_region     OSM roads (those the imagery reaches) -> local frame, road network, tiles (this shard's)
//   open_inputs        the ground truth in the region's frame
//   infer_lane_images  tiles -> masked imagery -> lane source -> batch files (lanes/b%06d.bin), each batch
//                      handed on in tile order (kept batches read back)
//   RoadMapper         (road_mapper.h) those batches -> per-road lanes, each road mapped once its tiles are in
//   read_shard_lanes   the per-road lanes of finished shards (a merge's input)
//   build_lane_map     per-road lanes -> joined lanes -> an HD map in the region's frame
//   build_lanelet_map  lines + OSM roads -> lanelets with successors
//   export_map         map.geojson, map.osm (Lanelet2), lanes.geojson
// Bad input is an InputError (files.h) naming the file; nothing is written before the inputs are checked.
#include "batch_file.h"
#include "config.h"
#include "lane_source.h"

#include "host/geo/geo.h"
#include "host/hdmap/map.h"
#include "host/imagery/imagery.h"
#include "host/mapper/mapper.h"
#include "host/osm/osm.h"
#include "host/tiling/raster.h"
#include "host/tiling/road_network.h"
#include "host/tiling/tiles.h"

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

namespace pipeline {

// What became of the input's roads: the report and run.json state it.
struct RoadAccount {
    size_t ways_used = 0;                   // OSM ways (or GeoJSON lines) mapped
    std::map<std::string, size_t> skipped;  // ways not mapped, by reason (host::osm::RoadSet::skipped + imagery)
    std::map<std::string, size_t> lanes_from_class;  // used ways without lanes tags, by highway class: their
                                                     // width (the road mask) comes from the class table
};

struct Region {
    host::geo::LatLon origin;  // the centre of the roads' WGS84 bounds: the local frame's origin
    host::geo::LocalFrame frame;
    host::tiling::RoadNetwork net;              // every road of the region (masks see other shards' roads)
    std::vector<host::tiling::TileSpec> tiles;  // this run's tiles: the shard's roads only
    double min_lat_deg = 0, max_lat_deg = 0, min_lon_deg = 0, max_lon_deg = 0;  // the roads' bounds
    size_t roads = 0;                                                           // roads in this run's scope
    size_t region_tiles = 0;                                                    // tiles of the whole region
    RoadAccount account;
    std::vector<host::osm::Road> osm_roads;  // the mapped OSM ways (pieces), for the lanelets' topology
    // Where the data ends, local frame (lo, hi): the imagery's footprint and the --bbox; ways cut there get no
    // dead-end U-turns (host::lanelet::LaneletConfig::data_box). None for an oracle run without --bbox.
    std::optional<std::array<Eigen::Vector2d, 2>> data_box;
};

// The imagery of a run (null without --imagery: oracle runs). InputError for an unreadable source.
std::unique_ptr<host::imagery::ImagerySource> open_run_imagery(const RunConfig& config);

// Reads the roads (clipped to the bbox), keeps those that reach the imagery (when there is one: a way wholly
// outside it has nothing to see; the region's frame then centres on what is imaged), builds the network and
// places the tiles; with a shard, keeps the tiles of the shard's roads. InputError for unreadable OSM, a region
// without roads, imagery that covers none of them, or an empty shard.
Region prepare_region(const RunConfig& config, const host::imagery::ImagerySource* imagery);

struct RunInputs {
    std::optional<host::hdmap::Map> ground_truth;           // in the region's frame
    std::unique_ptr<host::imagery::ImagerySource> imagery;  // null without --imagery (oracle runs)
};

// The ground truth (if any) read into the region's frame, with the imagery already opened. A shard whose lane
// images come from the network does not read it (the merge scores; a city's truth is hundreds of MB of GeoJSON
// that every shard would parse): it only checks that the file can be opened.
RunInputs open_inputs(const RunConfig& config, const Region& region,
                      std::unique_ptr<host::imagery::ImagerySource> imagery);

// One tile's network input: the imagery cropped along the tile and masked to the roads (out.image, CV_8UC3 RGB,
// empty without imagery), and the road-shape fit (out.coeffs). out.imagery_complete is false where the imagery
// does not cover the tile; a run without imagery (oracle) has none and counts every tile as covered.
void prepare_tile_input(const Region& region, host::imagery::ImagerySource* imagery, const host::tiling::TileSpec& spec,
                        host::tiling::PreparedTile& out);

// Writes the batch files of the tiles that have none (a batch whose file exists is done) with lane images from
// source; `batch` tiles per file. Tiles are prepared on a worker thread (host::tiling::TileBatchProducer) while
// the source infers the batch before. on_batch (when set) receives every batch in tile order as it would be read
// back from its file: kept batches read back, new ones as written. Returns false when interrupted (finished
// batches are kept). ImageryReadError when the imagery fails to read.
using BatchSink = std::function<void(const std::vector<BatchTile>&)>;
bool infer_lane_images(const Region& region, host::imagery::ImagerySource* imagery, LaneSource& source,
                       const std::filesystem::path& lanes_dir, uint32_t batch, const BatchSink& on_batch = {});

// The per-road lanes of every shard in road order: a road lies wholly in one shard, so ordering by road id
// restores a single run's order.
std::vector<host::mapper::MappedLane> read_shard_lanes(const ShardSet& shards);

// Joins the per-road lanes and makes them an HD map in the region's frame; gaps are bridged only where they do
// not cross the mouth of another of the region's roads (unless MapperConfig::bridge_road_mouths).
host::hdmap::Map build_lane_map(std::vector<host::mapper::MappedLane> road_lanes,
                                const host::mapper::MapperConfig& config, const Region& region);

// Lanelets from the map's lines and the region's roads (host::lanelet::build_lanelets): lanes between the
// lines, driving directions, junction lanelets, successors. The lines map itself is left as it is.
// shard: only the roads of the region's tiles (a shard run's own roads).
// cfg: the run's lanelet_config; its data_box is set here (the region's imagery footprint and --bbox).
host::hdmap::Map build_lanelet_map(const host::hdmap::Map& lines, const Region& region,
                                   host::lanelet::LaneletConfig cfg, bool shard = false,
                                   host::lanelet::LaneletStats* stats = nullptr);

// map.geojson (the lines, WGS84), map.osm (Lanelet2: the lanelets, their boundaries and the lines no lanelet
// uses) and lanes.geojson (the lane graph: centre lines with successor ids) in dir, each written atomically.
void export_map(const std::filesystem::path& dir, const host::hdmap::Map& lines, const host::hdmap::Map& lanelets);

}  // namespace pipeline
