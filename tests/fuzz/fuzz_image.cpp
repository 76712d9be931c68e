// Fuzz harness: host/imagery PlainImageSource (whatever OpenCV decodes: PNG, JPEG, TIFF, WebP, ...) georeferenced by
// a fixed world file, as `--imagery a.png` opens it, then one small read at the image's centre.
// Fine: host::imagery::Error, or a read that reports missing imagery.
#include "fuzz_common.h"
#include "fuzz_imagery.h"

#include "host/imagery/plain_image.h"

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
        sio_fuzz::read_centre(src);
    });
    return 0;
}
