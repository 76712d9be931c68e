#include "inputs.h"

#include "files.h"
#include "host/eval/lane_graph.h"
#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/io.h"
#include "host/imagery/geotiff.h"
#include "host/imagery/plain_image.h"
#include "host/imagery/slippy.h"

#include <filesystem>

namespace pipeline {
namespace fs = std::filesystem;

namespace {
std::string lower_ext(const fs::path& p) {
    std::string e = p.extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}
}  // namespace

// The boundaries derived from an aerial-lanes lane graph, georeferenced exactly as the imagery is
// (host::imagery::aerial_lanes_geotransform: the source's 111111 m per degree, linear in lon/lat), so labels and
// pixels agree; going through the tile's own metric frame instead would move points by up to 0.3 % of their
// distance from the centre (~0.8 m at the tile edge).
host::hdmap::Map read_aerial_lanes_map(const std::string& path, const std::optional<host::geo::LatLon>& origin,
                                       bool outer_edges) {
    namespace hd = host::hdmap;
    const hd::AerialLanesTile tile = hd::read_aerial_lanes(path);
    hd::BoundaryDerivation derivation;
    derivation.outer_edges = outer_edges;
    hd::Map map = hd::aerial_lanes_map(tile, derivation);
    // The whole lane graph (ways and junction links, with successors) as the lanes, for the lane-graph metrics:
    // aerial_lanes_map keeps only the way chains, without successors.
    map.lanes = host::eval::aerial_lane_graph_map(tile).lanes;
    const auto gt = host::imagery::aerial_lanes_geotransform(tile.corner_sw, tile.height_px, 1.0 / tile.m_per_px);
    const host::geo::LocalFrame frame(origin ? *origin : tile.centre_wgs84());
    auto convert = [&](Eigen::Vector2d& p) {
        const double col = p.x() / tile.m_per_px + 0.5 * tile.width_px,
                     row = 0.5 * tile.height_px - p.y() / tile.m_per_px;
        const host::geo::LatLon ll{gt[3] + col * gt[4] + row * gt[5], gt[0] + col * gt[1] + row * gt[2]};
        p = frame.to_local(ll);
    };
    for (auto& b : map.boundaries)
        for (auto& p : b.points_local) convert(p);
    for (auto& l : map.lanes)
        for (auto& p : l.centerline_local) convert(p);
    map.crs = frame.crs();
    return map;
}

host::hdmap::Map read_any_map(const std::string& path, const std::optional<host::geo::LatLon>& origin,
                              bool aerial_outer_edges) {
    namespace hd = host::hdmap;
    if (!fs::exists(path)) throw InputError(path + ": no such file");
    hd::ReadOptions opt;
    opt.origin = origin;
    const std::string ext = lower_ext(path), name = fs::path(path).filename().string();
    try {
        if (name.size() > 11 && name.compare(name.size() - 11, 11, "_lanes.json") == 0)
            return read_aerial_lanes_map(path, origin, aerial_outer_edges);
        if (ext == ".geojson") return hd::read_geojson(path, opt);
        if (ext == ".json") {
            if (name.rfind("log_map_archive", 0) == 0) return hd::read_argoverse2(path, std::nullopt, opt);
            return hd::read_geojson(path, opt);
        }
        if (ext == ".osm") return hd::read_lanelet2(path, opt);
        if (ext == ".txt") return hd::read_apollo(path, opt);
        if (ext == ".xodr") {
            hd::OpenDriveOptions o;
            o.read = opt;
            return hd::read_opendrive(path, o);
        }
    } catch (const hd::Error& e) { throw InputError(e.what()); }
    throw InputError(
        path + ": unknown HD map format (expected .geojson, Argoverse .json, Lanelet2 .osm, Apollo .txt or .xodr)");
}

constexpr std::size_t kGdalBlockCacheMb = 256;  // GDAL_CACHEMAX, when set, wins

std::unique_ptr<host::imagery::ImagerySource> open_imagery(const std::string& path, const std::string& world_crs,
                                                           bool aerial_lanes) {
    namespace im = host::imagery;
    if (!fs::exists(path)) throw InputError(path + ": no such file or folder");
    try {
        if (fs::is_directory(path)) return std::make_unique<im::SlippyTileSource>(path);
        const std::string ext = lower_ext(path);
        if (ext == ".tif" || ext == ".tiff") {
            // GDAL's block cache held the region's imagery decoded (its default limit is 5 % of the machine's
            // memory): 256 MB holds several km^2 of 256 px blocks at 0.25 m, far more than the tiles in flight.
            // 100 km town, oracle run: lane images 28.7-29.3 s at GDAL's default (645 MB at the stage's end),
            // 29.4-30.4 s at 128 MB (365 MB), 31.0-33.8 s at 32 MB (docs/DESIGN.md "Imagery block cache").
            im::limit_gdal_block_cache(kGdalBlockCacheMb);
            return std::make_unique<im::GeoTiffSource>(path);
        }
        if (aerial_lanes) {
            fs::path json = path;
            json.replace_filename(fs::path(path).stem().string() + "_lanes.json");
            if (!fs::exists(json)) throw InputError(path + ": --aerial-lanes needs " + json.string() + " beside it");
            return std::make_unique<im::PlainImageSource>(
                im::PlainImageSource::from_aerial_lanes(path, im::aerial_lanes_corner(json.string())));
        }
        return std::make_unique<im::PlainImageSource>(im::PlainImageSource::from_world_file(path, world_crs));
    } catch (const im::Error& e) { throw InputError(e.what()); }
}

}  // namespace pipeline
