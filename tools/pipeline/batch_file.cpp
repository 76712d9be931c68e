#include "batch_file.h"

#include "files.h"

#include <cstdio>
#include <cstring>
#include <string>

namespace pipeline {
namespace fs = std::filesystem;
namespace {
constexpr uint32_t kMagic = 0x4c4f4953;  // "SIOL"
}  // namespace

fs::path batch_path(const fs::path& lanes_dir, size_t b) {
    char name[32];
    std::snprintf(name, sizeof name, "b%06zu.bin", b);
    return lanes_dir / name;
}

void write_batch(const fs::path& path, const std::vector<uint32_t>& index, const std::vector<uint8_t>& present,
                 const std::vector<uint8_t>& probs) {
    std::string bytes;
    auto put32 = [&](uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
    put32(kMagic);
    put32(static_cast<uint32_t>(index.size()));
    size_t k = 0;
    const size_t per = kTileProbBytes;
    for (size_t i = 0; i < index.size(); ++i) {
        put32(index[i]);
        bytes.push_back(static_cast<char>(present[i]));
        if (present[i]) {
            bytes.append(reinterpret_cast<const char*>(probs.data() + k * per), per);
            ++k;
        }
    }
    write_file_atomic(path, bytes);
}

std::vector<BatchTile> read_batch(const fs::path& path) {
    const std::string b = read_file(path);
    size_t at = 0;
    auto get32 = [&]() {
        if (at + 4 > b.size()) throw InputError(path.string() + ": truncated batch file");
        uint32_t v;
        std::memcpy(&v, b.data() + at, 4);
        at += 4;
        return v;
    };
    if (get32() != kMagic) throw InputError(path.string() + ": not a lane-image batch file");
    const uint32_t n = get32();
    const size_t per = kTileProbBytes;
    std::vector<BatchTile> out(n);
    for (auto& t : out) {
        t.index = get32();
        if (at >= b.size()) throw InputError(path.string() + ": truncated batch file");
        t.present = b[at++] != 0;
        if (t.present) {
            if (at + per > b.size()) throw InputError(path.string() + ": truncated batch file");
            t.probs.assign(b.begin() + static_cast<std::ptrdiff_t>(at), b.begin() + static_cast<std::ptrdiff_t>(at + per));
            at += per;
        }
    }
    return out;
}

}  // namespace pipeline
