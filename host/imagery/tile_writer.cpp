#include "host/imagery/tile_writer.h"

#include "host/imagery/image_io.h"

#include <cmath>
#include <filesystem>

namespace host::imagery {

TileWriteReport write_slippy_tiles(ImagerySource& source, const Bounds& bbox_wgs84, int zoom, const std::string& dir,
                                   const TileWriteOptions& options) {
    constexpr int kTile_px = 256;
    if (zoom < 0 || zoom > 22) throw Error(dir + ": zoom " + std::to_string(zoom) + " is outside 0..22");
    if (!(bbox_wgs84.max_lat_deg > bbox_wgs84.min_lat_deg && bbox_wgs84.max_lon_deg > bbox_wgs84.min_lon_deg))
        throw Error(dir + ": empty bounding box");
    const Eigen::Vector2d nw = geo::web_mercator::to_pixel({bbox_wgs84.max_lat_deg, bbox_wgs84.min_lon_deg}, zoom);
    const Eigen::Vector2d se = geo::web_mercator::to_pixel({bbox_wgs84.min_lat_deg, bbox_wgs84.max_lon_deg}, zoom);
    const int last = (1 << zoom) - 1;
    const auto tile_of = [last](double px) { return std::clamp(int(std::floor(px / kTile_px)), 0, last); };
    const char* ext = options.format == TileFormat::kPng ? ".png" : ".jpg";
    TileWriteReport report;
    for (int x = tile_of(nw.x()); x <= tile_of(se.x()); ++x)
        for (int y = tile_of(nw.y()); y <= tile_of(se.y()); ++y) {
            const std::string name = std::to_string(zoom) + "/" + std::to_string(x) + "/" + std::to_string(y);
            const ReadResult r = source.read(OutputGrid::web_mercator_tile(zoom, x, y));
            if (!r) {
                report.missing.push_back(name + ": " + r.reason);
                continue;
            }
            detail::write_rgb((std::filesystem::path(dir) / (name + ext)).string(), *r.image, options.jpeg_quality);
            ++report.written;
        }
    return report;
}

}  // namespace host::imagery
