// Fuzz harness: host/hdmap read_aerial_lanes (an aerial-lanes sat_N_lanes.json), then the map derived from its lane
// graph (what --aerial-lanes and its ground truth use). Fine: host::hdmap::Error.
#include "fuzz_common.h"

#include "host/hdmap/aerial_lanes.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "sat_0_lanes.json");
    sio_fuzz::expect_only<host::hdmap::Error>([&] {
        const auto tile = host::hdmap::read_aerial_lanes(path);
        (void)host::hdmap::aerial_lanes_map(tile);
    });
    return 0;
}
