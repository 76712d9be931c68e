// Fuzz harness: host/imagery GeoTiffSource (GDAL: the header, georeferencing, CRS, overviews, the stretch of wide
// samples), as `--imagery a.tif` opens it, then one small read at the image's centre (blocks decoded).
// Fine: host::imagery::Error, or a read that reports missing imagery.
#include "fuzz_common.h"

#include "host/imagery/geotiff.h"

#include <cmath>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input.tif");
    sio_fuzz::expect_only<host::imagery::Error>([&] {
        host::imagery::GeoTiffSource src(path);
        const auto b = src.bounds_wgs84();
        const double lat = 0.5 * (b.min_lat_deg + b.max_lat_deg), lon = 0.5 * (b.min_lon_deg + b.max_lon_deg);
        if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 80.0 || std::abs(lon) > 180.0) return;
        const double extent_m = std::max(b.max_lat_deg - b.min_lat_deg, b.max_lon_deg - b.min_lon_deg) * 111e3;
        const double gsd = std::clamp(std::isfinite(extent_m) ? extent_m / 16.0 : 1.0, 0.01, 1e4);
        const host::geo::LocalFrame frame({lat, lon});
        (void)src.read(host::imagery::OutputGrid::local_rect(frame, {-8.0 * gsd, 8.0 * gsd}, gsd, 16, 16));
    });
    return 0;
}
