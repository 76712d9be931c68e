// Fuzz harness: host/hdmap read_argoverse2 (Argoverse 2 log map JSON; the city from the file name, as a real one gives
// it). Fine: host::hdmap::Error.
#include "fuzz_common.h"

#include "host/hdmap/io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = sio_fuzz::write_input(data, size, "log_map_archive_PIT.json");
    for (const bool lenient : {false, true}) {
        host::hdmap::ReadOptions opt;
        opt.lenient = lenient;
        sio_fuzz::expect_only<host::hdmap::Error>([&] { (void)host::hdmap::read_argoverse2(path, std::nullopt, opt); });
    }
    return 0;
}
