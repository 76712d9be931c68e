// Fuzz harness: host/hdmap read_apollo (Apollo base_map.txt, protobuf text format), strict and lenient.
// Fine: host::hdmap::Error.
#include "fuzz_common.h"

#include "host/hdmap/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "base_map.txt");
    for (const bool lenient : {false, true}) {
        host::hdmap::ReadOptions opt;
        opt.lenient = lenient;
        sio_fuzz::expect_only<host::hdmap::Error>([&] { (void)host::hdmap::read_apollo(path, opt); });
    }
    return 0;
}
