// Fuzz harness: host/osm read_roads on OSM XML or PBF (libosmium, by the file's suffix SIO_FUZZ_OSM_SUFFIX: built
// twice, fuzz_osm_xml and fuzz_osm_pbf), strict and lenient, then the road graph the tiler builds.
// Fine: host::osm::Error.
#include "fuzz_common.h"

#include "host/osm/osm.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input" SIO_FUZZ_OSM_SUFFIX);
    for (const bool lenient : {false, true}) {
        sio_fuzz::expect_only<host::osm::Error>([&] {
            host::osm::ReadOptions opt;
            opt.lenient = lenient;
            opt.skip_tunnels = true;
            auto set = host::osm::read_roads(path, opt);
            for (const auto& r : set.roads) (void)host::osm::length_m(r.geometry);
            (void)host::osm::build_road_graph(std::move(set.roads));
        });
    }
    return 0;
}
