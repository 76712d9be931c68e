// Fuzz harness: host/imagery GeoTiffSource (GDAL: the header, georeferencing, CRS, overviews, the stretch of wide
// samples), as `--imagery a.tif` opens it, then one small read at the image's centre (blocks decoded).
// Fine: host::imagery::Error, or a read that reports missing imagery.
#include "fuzz_common.h"
#include "fuzz_imagery.h"

#include "host/imagery/geotiff.h"

#include <cstdlib>

// GDAL's block cache defaults to 5 % of the RAM (1.2 GB here): with ASan's quarantine a 10-minute run reached
// 1.78 GB of its 2 GB RSS limit from cached blocks alone, which is not a finding. 64 MB keeps hostile inputs'
// own allocations the only thing the limit sees.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    ::setenv("GDAL_CACHEMAX", "64", 1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input.tif");
    sio_fuzz::expect_only<host::imagery::Error>([&] {
        host::imagery::GeoTiffSource src(path);
        sio_fuzz::read_centre(src);
    });
    return 0;
}
