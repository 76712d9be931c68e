#pragma once
// The lane images of one batch of tiles, as the run folder keeps them: lanes/b%06d.bin, written atomically, so a
// batch whose file exists and checks out is done (a killed run resumes after it) and a merge or re-map reads them
// back. A batch file is a cache: one that is missing, truncated or corrupt is recomputed (stages.cpp).
//
// Layout (little-endian), version 2:
//   magic "SIL2", tile count n,
//   n x { tile index (u32), has-imagery flag (u8), if set 3 x 256 x 256 bytes of class probabilities (0..255, CHW) },
//   CRC-32 (IEEE 802.3, as zlib's crc32) of every byte before it.
// Version 1 ("SIOL", the layout before the checksum) is the same without the CRC: still read, its structure and
// tile indices checked (a flipped probability byte in it goes unseen).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pipeline {

inline constexpr int kTilePx = 256;
inline constexpr size_t kTileProbBytes = size_t(3) * kTilePx * kTilePx;

struct BatchTile {
    uint32_t index = 0;    // the tile's index in the region's tile list
    bool present = false;  // false: no imagery covered the tile, no lane image
    std::vector<uint8_t> probs;
};

// The tiles a batch file must hold: indices first, first + 1, ..., first + count - 1, in order.
struct BatchSpec {
    uint32_t first = 0;
    uint32_t count = 0;
};

// The file of batch b in a run folder's lanes/ folder.
std::filesystem::path batch_path(const std::filesystem::path& lanes_dir, size_t b);

// probs holds the lane images of the present tiles only, in order. Always writes version 2.
void write_batch(const std::filesystem::path& path, const std::vector<uint32_t>& index,
                 const std::vector<uint8_t>& present, const std::vector<uint8_t>& probs);

// InputError naming the file when it cannot be read, is not a batch file, is truncated, fails its checksum or does
// not hold exactly the tiles of spec.
std::vector<BatchTile> read_batch(const std::filesystem::path& path, const BatchSpec& spec);

// Why the file cannot be used as the batch of spec ("missing", "truncated", "checksum mismatch", ...), or "" when
// read_batch would accept it. Reads the file but keeps no lane images.
std::string batch_problem(const std::filesystem::path& path, const BatchSpec& spec);

// CRC-32 (IEEE 802.3, reflected, as zlib's crc32): crc32(0, "123456789") == 0xCBF43926. Chained: pass the
// previous result as crc.
uint32_t crc32(uint32_t crc, const void* data, size_t size);

}  // namespace pipeline
