#pragma once
// Writes a slippy-map tile folder <dir>/<z>/<x>/<y>.{png,jpg} from any ImagerySource (tests, tools, and for
// viewing a region's imagery in a map viewer).
#include "host/imagery/imagery.h"

#include <string>
#include <vector>

namespace host::imagery {

enum class TileFormat { kPng, kJpeg };

struct TileWriteOptions {
    TileFormat format = TileFormat::kPng;
    int jpeg_quality = 95;
};

struct TileWriteReport {
    int written = 0;
    std::vector<std::string> missing;  // "z/x/y: reason" for each tile the source could not fill (not written)
};

// Every 256 x 256 tile at zoom that intersects bbox_wgs84, read from source through OutputGrid::web_mercator_tile.
// Tiles the source does not cover entirely are skipped and listed in the report, never written partially filled.
// Throws Error when a file cannot be written or the box is empty.
TileWriteReport write_slippy_tiles(ImagerySource& source, const Bounds& bbox_wgs84, int zoom, const std::string& dir,
                                   const TileWriteOptions& options = {});

}  // namespace host::imagery
