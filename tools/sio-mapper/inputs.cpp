#include "inputs.h"

#include "files.h"
#include "host/hdmap/io.h"
#include "host/imagery/geotiff.h"
#include "host/imagery/plain_image.h"
#include "host/imagery/slippy.h"

#include <filesystem>

namespace sio_cli {
namespace fs = std::filesystem;

namespace {
std::string lower_ext(const fs::path& p) {
    std::string e = p.extension().string();
    for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return e;
}
}  // namespace

host::hdmap::Map read_any_map(const std::string& path, const std::optional<host::geo::LatLon>& origin) {
    namespace hd = host::hdmap;
    if (!fs::exists(path)) throw InputError(path + ": no such file");
    hd::ReadOptions opt;
    opt.origin = origin;
    const std::string ext = lower_ext(path), name = fs::path(path).filename().string();
    try {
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
    } catch (const hd::Error& e) {
        throw InputError(e.what());
    }
    throw InputError(path + ": unknown HD map format (expected .geojson, Argoverse .json, Lanelet2 .osm, Apollo .txt or .xodr)");
}

std::unique_ptr<host::imagery::ImagerySource> open_imagery(const std::string& path, const std::string& world_crs,
                                                           bool aerial_lanes) {
    namespace im = host::imagery;
    if (!fs::exists(path)) throw InputError(path + ": no such file or folder");
    try {
        if (fs::is_directory(path)) return std::make_unique<im::SlippyTileSource>(path);
        const std::string ext = lower_ext(path);
        if (ext == ".tif" || ext == ".tiff") return std::make_unique<im::GeoTiffSource>(path);
        if (aerial_lanes) {
            fs::path json = path;
            json.replace_filename(fs::path(path).stem().string() + "_lanes.json");
            if (!fs::exists(json)) throw InputError(path + ": --aerial-lanes needs " + json.string() + " beside it");
            return std::make_unique<im::PlainImageSource>(im::PlainImageSource::from_aerial_lanes(path, im::aerial_lanes_corner(json.string())));
        }
        return std::make_unique<im::PlainImageSource>(im::PlainImageSource::from_world_file(path, world_crs));
    } catch (const im::Error& e) {
        throw InputError(e.what());
    }
}

}  // namespace sio_cli
