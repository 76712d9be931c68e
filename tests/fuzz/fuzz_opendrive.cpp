// Fuzz harness: host/hdmap read_opendrive (OpenDRIVE .xodr: the XML, then the reference lines sampled), strict and
// lenient. Fine: host::hdmap::Error.
#include "fuzz_common.h"

#include "host/hdmap/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "input.xodr");
    for (const bool lenient : {false, true}) {
        host::hdmap::OpenDriveOptions opt;
        opt.read.lenient = lenient;
        sio_fuzz::expect_only<host::hdmap::Error>([&] { (void)host::hdmap::read_opendrive(path, opt); });
    }
    return 0;
}
