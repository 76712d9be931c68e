#pragma once
#include <cstddef>
// GeoTIFF (or any georeferenced raster GDAL reads) in any CRS GDAL/PROJ knows.
#include "host/imagery/imagery.h"

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace host::imagery {

struct GeoTiffOptions {
    // Samples wider than 8 bit (uint16, int16, float) are stretched linearly: [lo, hi] -> [0, 255], clamped.
    // Unset: lo, hi = the 0.5th and 99.5th percentiles of all colour samples of the file (one range for all
    // bands, so the colour balance is kept; computed once at open on a <= 512 px decimated read).
    std::optional<std::pair<double, double>> stretch_range;
};

// GDAL keeps decoded blocks in one cache per process, by default up to 5 % of the machine's memory: a run reads
// every tile of a region once or twice, so the cache ends up holding the region's imagery decoded (387 MB for the
// 107 km town, 1.07 GB for the 308 km one; on a 128 GB cluster node up to 6.4 GB per task). Sets its limit to
// `mb` unless the user set GDAL_CACHEMAX (environment or --config), which then wins. Call before reading.
void limit_gdal_block_cache(std::size_t mb);

// Reads only the window a request needs, at the overview level whose resolution is closest to and not coarser
// than the request (choose_overview_level). Bands: R, G, B by colour interpretation, else bands 1-3; one band
// (or grey + alpha) is grey, replicated to R = G = B. GDAL's mask band (alpha, nodata) marks missing imagery.
class GeoTiffSource final : public ImagerySource {
public:
    // Throws Error naming the file: missing, not a raster, no geotransform, no CRS, a CRS OGR cannot transform,
    // a paletted or complex-valued raster.
    explicit GeoTiffSource(const std::string& path, const GeoTiffOptions& options = {});
    ~GeoTiffSource() override;
    GeoTiffSource(GeoTiffSource&&) noexcept;
    GeoTiffSource& operator=(GeoTiffSource&&) noexcept;

    std::string describe() const override;
    Bounds bounds_wgs84() const override;

    int width_px() const;
    int height_px() const;
    GeoTransform geotransform() const;
    // Full-resolution pixels per overview pixel, one per overview (GDAL's order).
    std::vector<double> overview_factors() const;
    // The stretch in use ({0, 255} for 8-bit files).
    std::pair<double, double> stretch_range() const;
    // The full-resolution source pixel coordinates (origin at the top-left corner of the top-left pixel) at which
    // read() samples every output pixel centre: CV_64FC2, (x = column, y = row). For checks against the file's
    // geotransform.
    cv::Mat source_coords(const OutputGrid& grid) const;

private:
    ReadResult read_impl(const OutputGrid& grid, Coverage coverage) override;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// 0 (full resolution) or the 1-based index k of the overview with the largest factor (full-resolution pixels per
// overview pixel) not above source_px_per_output_px: the coarsest overview that is still at least as fine as the
// request, i.e. the one closest to it from the fine side.
int choose_overview_level(const std::vector<double>& overview_factors, double source_px_per_output_px);

}  // namespace host::imagery
