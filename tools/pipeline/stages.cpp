#include "stages.h"

#include "batch_file.h"
#include "files.h"
#include "inputs.h"
#include "progress.h"
#include "host/hdmap/io.h"
#include "host/lanelet/lanelet.h"
#include "host/osm/geojson.h"
#include "host/osm/osm.h"
#include "host/tiling/producer.h"
#include "host/tiling/raster.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <set>

#include <fcntl.h>
#include <unistd.h>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

host::hdmap::BoundaryType boundary_type(int lane_class) {
    switch (lane_class) {
        case 0: return host::hdmap::BoundaryType::kWhiteBroken;
        case 1: return host::hdmap::BoundaryType::kWhiteSolid;
        default: return host::hdmap::BoundaryType::kYellowSolid;
    }
}

host::osm::RoadSet read_region_roads(const RunConfig& c) {
    host::osm::ReadOptions ro;
    ro.skip_tunnels = true;  // out of sight from above: nothing for the network to see
    if (!c.highway_classes.empty()) ro.highway_classes = c.highway_classes;
    if (c.bbox) ro.bbox = host::osm::BBox{(*c.bbox)[1], (*c.bbox)[0], (*c.bbox)[3], (*c.bbox)[2]};
    try {
        return host::osm::read_any_roads(c.osm, ro);
    } catch (const host::osm::Error& e) { throw InputError(e.what()); }
}

struct Bounds {
    double min_lat = 1e9, max_lat = -1e9, min_lon = 1e9, max_lon = -1e9;
};

Bounds bounds_of(const host::osm::RoadSet& roads) {
    Bounds b;
    for (const auto& r : roads.roads)
        for (const auto& p : r.geometry) {
            b.min_lat = std::min(b.min_lat, p.lat_deg), b.max_lat = std::max(b.max_lat, p.lat_deg);
            b.min_lon = std::min(b.min_lon, p.lon_deg), b.max_lon = std::max(b.max_lon, p.lon_deg);
        }
    return b;
}

// Drops the roads with no point within kImageryMarginM of the imagery's bounds (a tile along a road reaches
// that far beside it); InputError when none is left.
void keep_imaged_roads(host::osm::RoadSet& roads, const host::imagery::ImagerySource& imagery, const RunConfig& c,
                       RoadAccount& account) {
    constexpr double kImageryMarginM = 50.0;
    const auto b = imagery.bounds_wgs84();
    const double mid_lat = 0.5 * (b.min_lat_deg + b.max_lat_deg);
    const double dlat = kImageryMarginM / 111000.0, dlon = dlat / std::max(0.05, std::cos(mid_lat * M_PI / 180.0));
    const auto imaged = [&](const host::osm::Road& r) {
        return std::any_of(r.geometry.begin(), r.geometry.end(), [&](const host::geo::LatLon& p) {
            return p.lat_deg >= b.min_lat_deg - dlat && p.lat_deg <= b.max_lat_deg + dlat &&
                   p.lon_deg >= b.min_lon_deg - dlon && p.lon_deg <= b.max_lon_deg + dlon;
        });
    };
    const Bounds all = bounds_of(roads);
    std::set<int64_t> outside;
    for (const auto& r : roads.roads)
        if (!imaged(r)) outside.insert(r.way_id);
    std::erase_if(roads.roads, [&](const host::osm::Road& r) { return !imaged(r); });
    for (const auto& r : roads.roads) outside.erase(r.way_id);  // a way with one piece in view is used
    if (!outside.empty()) account.skipped["outside the imagery"] = outside.size();
    if (roads.roads.empty())
        throw InputError(c.imagery + ": the imagery does not cover the OSM region (roads span lat " +
                         std::to_string(all.min_lat) + ".." + std::to_string(all.max_lat) + ", lon " +
                         std::to_string(all.min_lon) + ".." + std::to_string(all.max_lon) + ")");
}

}  // namespace

std::unique_ptr<host::imagery::ImagerySource> open_run_imagery(const RunConfig& c) {
    if (c.imagery.empty()) return nullptr;
    return open_imagery(c.imagery, c.imagery_crs, c.aerial_lanes);
}

namespace {

// The box, in the region's frame, where the imagery and the --bbox both reach (Region::data_box).
std::optional<std::array<Eigen::Vector2d, 2>> data_box(const RunConfig& c, const host::imagery::ImagerySource* imagery,
                                                       const host::geo::LocalFrame& frame) {
    std::optional<Bounds> b;
    if (imagery) {
        const host::imagery::Bounds f = imagery->bounds_wgs84();
        b = Bounds{f.min_lat_deg, f.max_lat_deg, f.min_lon_deg, f.max_lon_deg};
    }
    if (c.bbox) {
        const auto& [min_lon, min_lat, max_lon, max_lat] = *c.bbox;
        const Bounds x{min_lat, max_lat, min_lon, max_lon};
        b = b ? Bounds{std::max(b->min_lat, x.min_lat), std::min(b->max_lat, x.max_lat),
                       std::max(b->min_lon, x.min_lon), std::min(b->max_lon, x.max_lon)}
              : x;
    }
    if (!b) return std::nullopt;
    // The corners' local coordinates; the box around them (the frame's grid turns slightly against the meridians).
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = -lo;
    for (const double lat : {b->min_lat, b->max_lat})
        for (const double lon : {b->min_lon, b->max_lon}) {
            const Eigen::Vector2d p = frame.to_local({lat, lon});
            lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        }
    return std::array<Eigen::Vector2d, 2>{lo, hi};
}

}  // namespace

Region prepare_region(const RunConfig& c, const host::imagery::ImagerySource* imagery) {
    host::osm::RoadSet roads = read_region_roads(c);
    RoadAccount account;
    account.skipped = roads.skipped;
    if (imagery) keep_imaged_roads(roads, *imagery, c, account);
    for (const auto& r : roads.roads)
        if (!r.lanes && !r.lanes_forward && !r.lanes_backward) ++account.lanes_from_class[r.highway];
    std::set<int64_t> ways;
    for (const auto& r : roads.roads) ways.insert(r.way_id);
    account.ways_used = ways.size();
    const Bounds b = bounds_of(roads);
    const host::geo::LatLon origin{(b.min_lat + b.max_lat) / 2, (b.min_lon + b.max_lon) / 2};
    const host::geo::LocalFrame frame(origin);
    Region region{origin,
                  frame,
                  host::tiling::make_road_network(roads.roads, frame, {}),
                  {},
                  b.min_lat,
                  b.max_lat,
                  b.min_lon,
                  b.max_lon,
                  0,
                  0,
                  std::move(account),
                  std::move(roads.roads),
                  data_box(c, imagery, frame)};
    host::tiling::TilingConfig tc;
    tc.stride_m = c.stride_m;
    tc.orientation = c.north_up ? host::tiling::Orientation::kNorthUp : host::tiling::Orientation::kRoadAligned;
    region.tiles = host::tiling::place_tiles(region.net, tc);
    region.region_tiles = region.tiles.size();
    region.roads = region.net.roads.size();
    if (c.shard.active()) {
        // The region's roads, frame and tiles; this shard keeps the tiles of its own roads.
        const std::vector<int> shard = shard_of_roads(region.net, c.shard.count, c.shard.layout);
        std::erase_if(region.tiles, [&](const host::tiling::TileSpec& t) { return shard[t.road] != c.shard.index; });
        region.roads = static_cast<size_t>(std::count(shard.begin(), shard.end(), c.shard.index));
        if (region.tiles.empty())
            throw InputError("--shard " + std::to_string(c.shard.index + 1) + "/" + std::to_string(c.shard.count) +
                             ": no roads of " + c.osm + " fall into this shard; use fewer shards");
    }
    if (region.tiles.empty()) throw InputError(c.osm + ": no tiles: the region has no roads to map");
    return region;
}

RunInputs open_inputs(const RunConfig& c, const Region& region, std::unique_ptr<host::imagery::ImagerySource> imagery) {
    RunInputs in;
    in.imagery = std::move(imagery);
    if (c.ground_truth.empty()) return in;
    if (c.shard.active() && !c.oracle) {
        if (!std::ifstream(c.ground_truth, std::ios::binary)) throw InputError(c.ground_truth + ": cannot be read");
        return in;
    }
    in.ground_truth = read_any_map(c.ground_truth, region.origin);
    return in;
}

void prepare_tile_input(const Region& region, host::imagery::ImagerySource* imagery, const host::tiling::TileSpec& spec,
                        host::tiling::PreparedTile& out) {
    out.image.release();
    out.imagery_complete = true;
    if (imagery) {
        const auto r = imagery->read_tile(region.frame, spec.geometry);
        out.imagery_complete = r.image.has_value();
        if (out.imagery_complete) {
            const cv::Mat mask = host::tiling::render_road_mask(region.net, spec.geometry, host::tiling::MaskConfig{});
            // The masked pixels straight into the network's input: no per-tile staging copy.
            out.image = cv::Mat::zeros(kTilePx, kTilePx, CV_8UC3);
            r.image->copyTo(out.image, mask);
        }
    }
    const auto fit = host::tiling::fit_road_shape(region.net.roads[spec.road], spec);
    for (int k = 0; k < 3; ++k) out.coeffs[k] = static_cast<float>(fit.coeffs[k]);
}

namespace {

// The tiles of batch b: batches hold `batch` consecutive tiles, the last one the rest.
BatchSpec batch_spec(size_t tiles, uint32_t batch, size_t b) {
    const size_t first = b * batch;
    return {static_cast<uint32_t>(first), static_cast<uint32_t>(std::min(tiles, first + batch) - first)};
}

// A test hook read from the environment: a count of batches, or none when the variable is unset or empty.
std::optional<size_t> batch_count_hook(const char* name) {
    const char* v = std::getenv(name);
    if (!v || !*v) return std::nullopt;
    char* end = nullptr;
    const unsigned long long k = std::strtoull(v, &end, 10);
    if (*end != '\0' || *v == '-')
        throw InputError(std::string(name) + "=" + v + ": expected a number of batches (a test hook)");
    std::fprintf(stderr, "note: test hook %s=%llu is set\n", name, k);
    return static_cast<size_t>(k);
}

// With SIO_TEST_STOP_ONCE=<marker file> set, SIO_TEST_STOP_AFTER_BATCHES stops only the first process to reach
// the stop, the one that creates the marker (O_EXCL): of a scheduler's tasks, which all see the same environment,
// one fails once (tests/tools/cli_slurm_test.sh) and its retry runs on.
bool stop_claimed() {
    const char* marker = std::getenv("SIO_TEST_STOP_ONCE");
    if (!marker || !*marker) return true;
    const int fd = ::open(marker, O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd < 0) return false;
    ::close(fd);
    return true;
}

// Which batches need computing. A batch file is a cache, so one that is truncated, corrupt or missing between
// kept ones (deleted by hand, lost with a disk) is recomputed with a note rather than refused.
std::vector<bool> batches_to_compute(const fs::path& lanes_dir, size_t tiles, uint32_t batch) {
    const size_t nb = (tiles + batch - 1) / batch;
    std::vector<std::string> problem(nb);
    size_t last_present = 0;  // one past the last batch whose file exists
    for (size_t b = 0; b < nb; ++b) {
        problem[b] = batch_problem(batch_path(lanes_dir, b), batch_spec(tiles, batch, b));
        if (problem[b] != "missing") last_present = b + 1;
    }
    std::vector<bool> todo(nb, false);
    size_t kept = 0;
    for (size_t b = 0; b < nb; ++b) {
        if (problem[b].empty()) {
            ++kept;
            continue;
        }
        todo[b] = true;
        // A missing batch after the last present one is work not yet done (a fresh or interrupted run), no news.
        if (problem[b] == "missing" && b >= last_present) continue;
        std::fprintf(stderr, "note: %s: %s; recomputing the batch\n", batch_path(lanes_dir, b).c_str(),
                     problem[b] == "missing" ? "missing (later batches exist)" : problem[b].c_str());
    }
    if (kept > 0 && kept < nb)
        std::fprintf(stderr, "lanes: resuming: %zu of %zu batches kept in %s\n", kept, nb, lanes_dir.c_str());
    return todo;
}

}  // namespace

namespace {

// An imagery read failure of one tile, carried from the producer's worker to the loop that knows the run's state.
struct TileReadError : std::runtime_error {
    TileReadError(const std::string& what, size_t tile) : std::runtime_error(what), tile(tile) {}
    size_t tile;
};

// The tiles of the batches to compute, in order: producer position j is tile todo_tiles[j]. Every batch but the
// region's last is full, so the producer's batches (j / batch) are exactly the batches to compute.
std::vector<size_t> tiles_to_compute(const std::vector<bool>& todo, size_t n, uint32_t batch) {
    std::vector<size_t> tiles;
    for (size_t b = 0; b < todo.size(); ++b) {
        if (!todo[b]) continue;
        const BatchSpec spec = batch_spec(n, batch, b);
        for (size_t i = spec.first; i < size_t(spec.first) + spec.count; ++i) tiles.push_back(i);
    }
    return tiles;
}

// A batch's tiles as read_batch would return them from the file just written.
std::vector<BatchTile> batch_tiles(const std::vector<uint32_t>& index, const std::vector<uint8_t>& present,
                                   const std::vector<uint8_t>& probs) {
    std::vector<BatchTile> tiles(index.size());
    size_t k = 0;
    for (size_t i = 0; i < index.size(); ++i) {
        tiles[i].index = index[i];
        tiles[i].present = present[i] != 0;
        if (!tiles[i].present) continue;
        tiles[i].probs.assign(probs.begin() + std::ptrdiff_t(k * kTileProbBytes),
                              probs.begin() + std::ptrdiff_t((k + 1) * kTileProbBytes));
        ++k;
    }
    return tiles;
}

}  // namespace

bool infer_lane_images(const Region& region, host::imagery::ImagerySource* imagery, LaneSource& source,
                       const fs::path& lanes_dir, uint32_t batch, const BatchSink& on_batch) {
    // Test hooks (tests/tools/cli_resume_test.sh, cli_heal_test.sh): behave as if interrupted, or stop the process
    // (SIGSTOP) for the test to kill or resume, once this many batches were written, so a resume is always tested
    // mid-run.
    const std::optional<size_t> stop_after = batch_count_hook("SIO_TEST_STOP_AFTER_BATCHES");
    const std::optional<size_t> pause_after = batch_count_hook("SIO_TEST_PAUSE_AFTER_BATCHES");
    const size_t n = region.tiles.size();
    const std::vector<bool> todo = batches_to_compute(lanes_dir, n, batch);
    const size_t kept = size_t(std::count(todo.begin(), todo.end(), false));
    const std::vector<size_t> tiles = tiles_to_compute(todo, n, batch);
    Progress bar("lanes", n);
    bar.advance(n - tiles.size());
    // Tiles are read, masked and fitted on a worker thread while the device infers the batch before (one worker:
    // on lavapipe the device's threads share the same cores); a window of two batches bounds the memory.
    host::tiling::TileBatchProducer producer(
        tiles.size(),
        [&](size_t j, host::tiling::PreparedTile& out) {
            try {
                prepare_tile_input(region, imagery, region.tiles[tiles[j]], out);
            } catch (const host::imagery::Error& e) { throw TileReadError(e.what(), tiles[j]); }
            out.index = tiles[j];
        },
        host::tiling::ProducerConfig{batch, 1, 2});
    size_t written = 0;
    for (size_t b = 0; b < todo.size() && !interrupted(); ++b) {
        if (!todo[b]) {  // a kept batch: read back, so that a resumed run maps exactly what a fresh one would
            if (on_batch) on_batch(read_batch(batch_path(lanes_dir, b), batch_spec(n, batch, b)));
            continue;
        }
        if (stop_after && written == *stop_after && stop_claimed()) return false;
        std::optional<host::tiling::TileBatch> next;
        try {
            next = producer.next();
        } catch (const TileReadError& e) {
            std::string m = e.what();
            char where[96];
            std::snprintf(where, sizeof where, " at tile %zu of %zu; %zu finished batches kept in ", e.tile + 1, n,
                          kept + written);
            m.append(where).append(lanes_dir.string()).append(": the same command resumes once the file reads");
            throw ImageryReadError(m);
        }
        std::vector<uint32_t> index;
        std::vector<uint8_t> present;
        std::vector<TileInput> inputs;
        for (const auto& t : next->tiles) {
            index.push_back(static_cast<uint32_t>(t.index));
            present.push_back(t.imagery_complete ? 1 : 0);
            if (!t.imagery_complete) continue;
            TileInput& in = inputs.emplace_back();
            in.geometry = region.tiles[t.index].geometry;
            in.coeffs = t.coeffs;
            if (!t.image.empty()) in.rgb.assign(t.image.data, t.image.data + t.image.total() * t.image.elemSize());
        }
        std::vector<uint8_t> probs;
        source.infer(inputs, probs);
        write_batch(batch_path(lanes_dir, b), index, present, probs);
        bar.advance(index.size());
        if (on_batch) on_batch(batch_tiles(index, present, probs));
        if (++written == pause_after) std::raise(SIGSTOP);
    }
    return !interrupted();
}

std::vector<host::mapper::MappedLane> read_shard_lanes(const ShardSet& shards) {
    std::vector<host::mapper::MappedLane> lanes;
    for (const fs::path& dir : shards.dirs) {
        const fs::path p = dir / "road_lanes.json";
        json j;
        try {
            j = json::parse(read_file(p));
        } catch (const json::exception&) {
            throw InputError(p.string() + ": unreadable lane list (truncated or corrupt?)");
        }
        for (auto& l : lanes_from_json(j, p.string())) lanes.push_back(std::move(l));
    }
    std::stable_sort(
        lanes.begin(), lanes.end(),
        [](const host::mapper::MappedLane& a, const host::mapper::MappedLane& b) { return a.road_id < b.road_id; });
    return lanes;
}

host::mapper::BridgeFilter road_mouth_filter(const host::tiling::RoadNetwork& net) {
    // A gap crossed by the centre line of a road that carries neither piece, at more than 30 degrees, is that
    // road's mouth: the paint stops there (Karlsruhe's edge lines at side roads, with ground-truth lane images:
    // the bridges there were unmatched edges). A side road's centre line ends at the junction node, so the line
    // on the far side of a T-junction, which the side road does not reach, is still bridged; roads parallel to
    // the gap (a service road beside the carriageway) do not count.
    return [&net](const Eigen::Vector2d& from, const Eigen::Vector2d& to, const host::mapper::MappedLane& a,
                  const host::mapper::MappedLane& b) {
        const Eigen::Vector2d gap = to - from;
        if (gap.norm() < 1e-6) return true;
        const Eigen::Vector2d dir = gap.normalized();
        const auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
            return u.x() * v.y() - u.y() * v.x();
        };
        for (const auto& ref : net.index.query(from.cwiseMin(to), from.cwiseMax(to))) {
            const host::tiling::LocalRoad& r = net.roads[ref.road];
            if (r.way_id == a.road_id || r.way_id == b.road_id) continue;
            const Eigen::Vector2d& p = r.points_local[ref.segment];
            const Eigen::Vector2d& q = r.points_local[ref.segment + 1];
            const Eigen::Vector2d e = q - p;
            if (e.norm() < 1e-9 || std::abs(e.normalized().dot(dir)) > std::cos(30.0 * M_PI / 180.0)) continue;
            // The two segments intersect: each one's ends lie on both sides of the other's line.
            const double d1 = cross(gap, p - from), d2 = cross(gap, q - from);
            const double d3 = cross(e, from - p), d4 = cross(e, to - p);
            if (d1 * d2 <= 0.0 && d3 * d4 <= 0.0) return false;
            // Or the gap's middle lies on that road's carriageway, beside it and not beyond where it ends (a side
            // road ends at the junction node; its width does not reach across the road it meets).
            double t = 0.0;
            const double dm = host::mapper::segment_distance2(p, q, 0.5 * (from + to), t);
            const bool beyond_end =
                (ref.segment == 0 && t <= 0.0) || (ref.segment + 2 == r.points_local.size() && t >= 1.0);
            if (!beyond_end && dm <= 0.25 * r.width_m * r.width_m) return false;
        }
        return true;
    };
}

host::hdmap::Map build_lane_map(std::vector<host::mapper::MappedLane> road_lanes,
                                const host::mapper::MapperConfig& config, const Region& region) {
    const host::geo::LocalFrame& frame = region.frame;
    const auto lanes = host::mapper::finish_lanes(
        std::move(road_lanes), config,
        config.bridge_road_mouths ? host::mapper::BridgeFilter{} : road_mouth_filter(region.net));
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
        map.boundaries.push_back(std::move(bd));
    }
    return map;
}

host::hdmap::Map build_lanelet_map(const host::hdmap::Map& lines, const Region& region,
                                   host::lanelet::LaneletConfig cfg, bool shard, host::lanelet::LaneletStats* stats) {
    // A shard's lanelets are its own roads' (the merge builds the region's from the merged lines): the region's
    // every road gave each of 16 shards of a 10 km town 641 of the region's 657 lanelets, most without lines.
    std::set<int64_t> own;
    if (shard)
        for (const auto& t : region.tiles) own.insert(region.net.roads[t.road].way_id);
    std::vector<host::lanelet::LaneletRoad> roads;
    roads.reserve(region.osm_roads.size());
    for (const auto& r : region.osm_roads)
        if (!shard || own.count(r.way_id))
            roads.push_back(host::lanelet::lanelet_road(r, region.frame, host::tiling::road_width_m(r, {})));
    host::hdmap::Map map = lines;
    cfg.data_box = region.data_box;
    const host::lanelet::LaneletStats st = host::lanelet::build_lanelets(map, roads, cfg);
    if (stats) *stats = st;
    return map;
}

void export_map(const fs::path& dir, const host::hdmap::Map& lines, const host::hdmap::Map& lanelets) {
    // Streamed to the files: a 300 km region's three texts and the documents they were dumped from held ~330 MB.
    write_file_atomic(dir / "map.geojson", [&](std::ostream& out) { host::hdmap::write_geojson(lines, out); });
    write_file_atomic(dir / "map.osm", [&](std::ostream& out) { host::hdmap::write_lanelet2(lanelets, out); });
    write_file_atomic(dir / "lanes.geojson",
                      [&](std::ostream& out) { host::lanelet::write_lane_graph_geojson(lanelets, out); });
}

}  // namespace pipeline
