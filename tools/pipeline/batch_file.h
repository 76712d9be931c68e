#pragma once
// The lane images of one batch of tiles, as the run folder keeps them: lanes/b%06d.bin, written atomically, so a
// batch whose file exists is done (a killed run resumes after it) and a merge or re-map reads them back.
// Layout: magic "SIOL", tile count, then per tile its index, a has-imagery flag and, if set, 3 x 256 x 256 bytes
// of class probabilities (0..255, CHW).
#include <cstdint>
#include <filesystem>
#include <vector>

namespace pipeline {

inline constexpr int kTilePx = 256;
inline constexpr size_t kTileProbBytes = size_t(3) * kTilePx * kTilePx;

struct BatchTile {
    uint32_t index = 0;    // the tile's index in the region's tile list
    bool present = false;  // false: no imagery covered the tile, no lane image
    std::vector<uint8_t> probs;
};

// The file of batch b in a run folder's lanes/ folder.
std::filesystem::path batch_path(const std::filesystem::path& lanes_dir, size_t b);

// probs holds the lane images of the present tiles only, in order.
void write_batch(const std::filesystem::path& path, const std::vector<uint32_t>& index,
                 const std::vector<uint8_t>& present, const std::vector<uint8_t>& probs);
// InputError naming the file when it is not a batch file or is truncated.
std::vector<BatchTile> read_batch(const std::filesystem::path& path);

}  // namespace pipeline
