// Fuzz harness: host/imagery PlainImageSource (whatever OpenCV decodes: PNG, JPEG, TIFF, WebP, ...) georeferenced by
// a fixed world file, as `--imagery a.png` opens it, then one small read at the image's centre.
// Fine: host::imagery::Error, or a read that reports missing imagery.
#include "fuzz_common.h"

#include "host/imagery/plain_image.h"

#include <cmath>

namespace {

// A small grid around the source's centre, about the source's own size (so reads sample the decoded pixels).
void read_centre(host::imagery::ImagerySource& src) {
    const auto b = src.bounds_wgs84();
    const double lat = 0.5 * (b.min_lat_deg + b.max_lat_deg), lon = 0.5 * (b.min_lon_deg + b.max_lon_deg);
    if (!std::isfinite(lat) || !std::isfinite(lon) || std::abs(lat) > 80.0 || std::abs(lon) > 180.0) return;
    const double extent_m = std::max(b.max_lat_deg - b.min_lat_deg, b.max_lon_deg - b.min_lon_deg) * 111e3;
    const double gsd = std::clamp(std::isfinite(extent_m) ? extent_m / 16.0 : 1.0, 0.01, 1e4);
    const host::geo::LocalFrame frame({lat, lon});
    (void)src.read(host::imagery::OutputGrid::local_rect(frame, {-8.0 * gsd, 8.0 * gsd}, gsd, 16, 16));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const std::string world = [] {
        // 1e-5 deg per pixel, top-left pixel centre at (11.5 E, 48.1 N): a plausible aerial image.
        const std::string text = "0.00001\n0\n0\n-0.00001\n11.5\n48.1\n";
        return sio_fuzz::write_input(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "input.pgw");
    }();
    (void)world;
    const std::string path = sio_fuzz::write_input(data, size, "input.png");
    sio_fuzz::expect_only<host::imagery::Error>([&] {
        auto src = host::imagery::PlainImageSource::from_world_file(path);
        read_centre(src);
    });
    return 0;
}
