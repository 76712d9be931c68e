// The read both imagery harnesses make after opening a source (fuzz_image, fuzz_geotiff).
#pragma once

#include "host/imagery/imagery.h"

#include <algorithm>
#include <cmath>

namespace sio_fuzz {

// One 16 x 16 px read at the source's centre, about the source's own size (so reads sample decoded pixels); a
// footprint without a usable centre is left unread.
inline void read_centre(host::imagery::ImagerySource& src) {
    const auto b = src.bounds_wgs84();
    const double lat = 0.5 * (b.min_lat_deg + b.max_lat_deg), lon = 0.5 * (b.min_lon_deg + b.max_lon_deg);
    if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 80.0 || std::abs(lon) > 180.0) return;
    const double extent_m = std::max(b.max_lat_deg - b.min_lat_deg, b.max_lon_deg - b.min_lon_deg) * 111e3;
    const double gsd = std::clamp(std::isfinite(extent_m) ? extent_m / 16.0 : 1.0, 0.01, 1e4);
    const host::geo::LocalFrame frame({lat, lon});
    (void)src.read(host::imagery::OutputGrid::local_rect(frame, {-8.0 * gsd, 8.0 * gsd}, gsd, 16, 16));
}

}  // namespace sio_fuzz
