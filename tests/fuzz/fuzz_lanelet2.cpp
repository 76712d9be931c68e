// Fuzz harness: host/hdmap read_lanelet2 (Lanelet2 OSM XML), strict and lenient. Fine: host::hdmap::Error.
#include "fuzz_common.h"

#include "host/hdmap/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input.osm");
    for (const bool lenient : {false, true}) {
        host::hdmap::ReadOptions opt;
        opt.lenient = lenient;
        sio_fuzz::expect_only<host::hdmap::Error>([&] { (void)host::hdmap::read_lanelet2(path, opt); });
    }
    return 0;
}
