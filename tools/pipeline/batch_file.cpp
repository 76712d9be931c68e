#include "batch_file.h"

#include "files.h"

#include <array>
#include <cstdio>
#include <cstring>

namespace pipeline {
namespace fs = std::filesystem;
namespace {

constexpr uint32_t kMagicV1 = 0x4c4f4953;  // "SIOL": no checksum
constexpr uint32_t kMagicV2 = 0x324c4953;  // "SIL2": CRC-32 trailer

// Slicing-by-8 tables: a batch is ~1.5 MB and a resumed run checks every kept one, so the CRC runs at memory
// speed rather than a byte per table lookup.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;
constexpr CrcTables make_crc_tables() {
    CrcTables t{};
    for (uint32_t i = 0; i < 256; ++i) {
        uint32_t c = i;
        for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        t[0][i] = c;
    }
    for (uint32_t i = 0; i < 256; ++i)
        for (size_t s = 1; s < 8; ++s) t[s][i] = (t[s - 1][i] >> 8) ^ t[0][t[s - 1][i] & 0xff];
    return t;
}
constexpr CrcTables kCrc = make_crc_tables();

// Parses a batch file's bytes. Returns why they are not the batch of spec ("" when they are); fills *tiles when
// given. Every length is checked before it is used, so a hostile count allocates nothing.
std::string parse_batch(const std::string& b, const BatchSpec& spec, std::vector<BatchTile>* tiles) {
    if (b.empty()) return "empty file";
    size_t at = 0;
    auto get32 = [&](uint32_t& v) {
        if (at + 4 > b.size()) return false;
        std::memcpy(&v, b.data() + at, 4);
        at += 4;
        return true;
    };
    const std::string truncated = "truncated (" + std::to_string(b.size()) + " bytes)";
    uint32_t magic = 0, n = 0;
    if (!get32(magic)) return truncated;
    if (magic != kMagicV1 && magic != kMagicV2) return "not a lane-image batch file";
    if (!get32(n)) return truncated;
    if (n != spec.count)
        return "holds " + std::to_string(n) + " tiles, the batch has " + std::to_string(spec.count) + " (corrupt?)";
    if (size_t(n) * 5 > b.size() - at) return truncated;  // each tile takes at least its index and flag
    if (tiles) tiles->assign(n, BatchTile{});
    for (uint32_t i = 0; i < n; ++i) {
        uint32_t index = 0;
        if (!get32(index) || at >= b.size()) return truncated;
        if (index != spec.first + i)
            return "tile " + std::to_string(i) + " has index " + std::to_string(index) + ", expected " +
                   std::to_string(spec.first + i) + " (corrupt?)";
        const uint8_t flag = static_cast<uint8_t>(b[at++]);
        if (flag > 1)
            return "tile " + std::to_string(i) + " has a has-imagery flag of " + std::to_string(flag) + " (corrupt?)";
        if (flag && at + kTileProbBytes > b.size()) return truncated;
        if (tiles) {
            BatchTile& t = (*tiles)[i];
            t.index = index;
            t.present = flag != 0;
            if (flag)
                t.probs.assign(b.begin() + static_cast<std::ptrdiff_t>(at),
                               b.begin() + static_cast<std::ptrdiff_t>(at + kTileProbBytes));
        }
        if (flag) at += kTileProbBytes;
    }
    if (magic == kMagicV1)
        return at == b.size() ? "" : std::to_string(b.size() - at) + " bytes after the last tile (corrupt?)";
    uint32_t stored = 0;
    if (!get32(stored)) return truncated;
    if (at != b.size()) return std::to_string(b.size() - at) + " bytes after the checksum (corrupt?)";
    if (crc32(0, b.data(), b.size() - 4) != stored) return "checksum mismatch (corrupt)";
    return "";
}

}  // namespace

uint32_t crc32(uint32_t crc, const void* data, size_t size) {
    const auto* p = static_cast<const uint8_t*>(data);
    uint32_t c = ~crc;
    for (; size >= 8; p += 8, size -= 8) {
        uint32_t lo, hi;
        std::memcpy(&lo, p, 4);
        std::memcpy(&hi, p + 4, 4);
        lo ^= c;
        c = kCrc[7][lo & 0xff] ^ kCrc[6][(lo >> 8) & 0xff] ^ kCrc[5][(lo >> 16) & 0xff] ^ kCrc[4][lo >> 24] ^
            kCrc[3][hi & 0xff] ^ kCrc[2][(hi >> 8) & 0xff] ^ kCrc[1][(hi >> 16) & 0xff] ^ kCrc[0][hi >> 24];
    }
    for (; size > 0; ++p, --size) c = kCrc[0][(c ^ *p) & 0xff] ^ (c >> 8);
    return ~c;
}

fs::path batch_path(const fs::path& lanes_dir, size_t b) {
    char name[32];
    std::snprintf(name, sizeof name, "b%06zu.bin", b);
    return lanes_dir / name;
}

void write_batch(const fs::path& path, const std::vector<uint32_t>& index, const std::vector<uint8_t>& present,
                 const std::vector<uint8_t>& probs) {
    std::string bytes;
    auto put32 = [&](uint32_t v) { bytes.append(reinterpret_cast<const char*>(&v), 4); };
    put32(kMagicV2);
    put32(static_cast<uint32_t>(index.size()));
    size_t k = 0;
    const size_t per = kTileProbBytes;
    for (size_t i = 0; i < index.size(); ++i) {
        put32(index[i]);
        bytes.push_back(static_cast<char>(present[i] ? 1 : 0));
        if (present[i]) {
            bytes.append(reinterpret_cast<const char*>(probs.data() + k * per), per);
            ++k;
        }
    }
    put32(crc32(0, bytes.data(), bytes.size()));
    write_file_atomic(path, bytes);
}

std::vector<BatchTile> read_batch(const fs::path& path, const BatchSpec& spec) {
    std::vector<BatchTile> out;
    const std::string problem = parse_batch(read_file(path), spec, &out);
    if (!problem.empty()) throw InputError(path.string() + ": bad lane-image batch file: " + problem);
    return out;
}

std::string batch_problem(const fs::path& path, const BatchSpec& spec) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return "missing";
    if (!fs::is_regular_file(path, ec)) return "not a regular file";
    try {
        return parse_batch(read_file(path), spec, nullptr);
    } catch (const InputError&) { return "cannot be read"; }
}

}  // namespace pipeline
