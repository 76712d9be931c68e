#pragma once
// What every harness shares: the input written to a file (every reader takes a path, as sio-mapper gives it one),
// and the rule that only the reader's documented error is a fine outcome. Anything else that escapes (another
// exception, std::bad_alloc from a claimed size) is reported and aborts, which libFuzzer records as a crash;
// ASan and UBSan reports abort by themselves.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <new>
#include <string>
#include <typeinfo>
#include <unistd.h>

namespace sio_fuzz {

// A folder of this process's own on a RAM disk when there is one (one file write per input is then cheap).
inline const std::filesystem::path& scratch_dir() {
    static const std::filesystem::path dir = [] {
        const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
        std::filesystem::path d = base / ("sio-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

// Writes the input to scratch_dir()/name (the name's suffix picks the format where a reader goes by it).
inline std::string write_input(const uint8_t* data, size_t size, const std::string& name) {
    const std::filesystem::path p = scratch_dir() / name;
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    f.close();
    return p.string();
}

[[noreturn]] inline void bug(const char* what, const char* detail) {
    std::fprintf(stderr, "sio_fuzz: BUG: %s: %s\n", what, detail);
    std::abort();
}

// Runs read(); the reader's documented error type Expected (and the listed Others) are fine, anything else a bug.
template <class Expected, class... Others, class F>
void expect_only(F&& read) {
    try {
        try {
            read();
        } catch (const Expected&) {}
    } catch (const std::bad_alloc&) {
        bug("std::bad_alloc escaped the reader (an allocation sized by the input?)", "");
    } catch (const std::exception& e) {
        if constexpr (sizeof...(Others) > 0) {
            if ((... || (dynamic_cast<const Others*>(&e) != nullptr))) return;
        }
        bug(typeid(e).name(), e.what());
    } catch (...) { bug("a non-std exception escaped the reader", ""); }
}

}  // namespace sio_fuzz
