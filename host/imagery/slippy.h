#pragma once
// A slippy-map tile folder <dir>/<z>/<x>/<y>.{png,jpg,jpeg,webp}: 256 x 256 px Web Mercator tiles (EPSG:3857,
// XYZ / Google numbering: y = 0 at the north edge), the way people download satellite imagery.
#include "host/imagery/imagery.h"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace host::imagery {

struct SlippyOptions {
    // Decoded tiles kept in memory, least recently used dropped first (256 MiB = 1365 RGB tiles).
    std::size_t cache_bytes = std::size_t(256) << 20;
    // When the folder's finest zoom is coarser than the GSD needs: read it anyway (true, upsampling), or report
    // the read missing (false).
    bool allow_coarser_zoom = false;
    // A read that would need more tiles than this is reported missing (it would be a request far coarser than
    // the folder's zooms, e.g. a whole city at zoom 19).
    int max_tiles_per_read = 1024;
};

// The zoom of a read is web_mercator::zoom_for_gsd(latitude of the grid centre, grid GSD) when the folder has it,
// else the next finer zoom it has (see SlippyOptions::allow_coarser_zoom). A tile that is absent, undecodable or
// not 256 x 256 px makes the read missing, with the tile named in the reason.
class SlippyTileSource final : public ImagerySource {
public:
    // Throws Error when dir is not a folder or holds no z/x/y tiles.
    explicit SlippyTileSource(const std::string& dir, const SlippyOptions& options = {});
    ~SlippyTileSource() override;
    SlippyTileSource(SlippyTileSource&&) noexcept;
    SlippyTileSource& operator=(SlippyTileSource&&) noexcept;

    std::string describe() const override;
    // The box of the finest zoom's tiles.
    Bounds bounds_wgs84() const override;

    // The zooms that hold tiles, ascending.
    const std::vector<int>& zooms() const;

    struct CacheStats {
        std::size_t bytes = 0;  // decoded tiles held
        std::size_t tiles = 0;
        std::size_t hits = 0;
        std::size_t misses = 0;  // decodes
    };
    CacheStats cache_stats() const;

private:
    ReadResult read_impl(const OutputGrid& grid, Coverage coverage) override;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace host::imagery
