#pragma once
#include "common/temp_dir.h"
// Shared fixtures of the trainer tests: a tiny config (every code path in milliseconds), seeded tiles,
// and a temporary folder.
#include <cstdint>
#include <filesystem>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "engine/model/config.h"
#include "engine/model/forward.h"

namespace sio_train::testing {

// 32x32 tiles, a 8x8 token grid (64 + 3 tokens: padding to 80 is exercised), 2 encoder blocks.
inline engine::model::SioNetConfig tiny_config() {
    engine::model::SioNetConfig c;
    c.name = "tiny";
    c.image_size = 32;
    c.patch_size = 4;
    c.width = 16;
    c.depth = 2;
    c.heads = 2;
    c.mlp_hidden = 24;
    c.reducer_convs = {{8, 1}};
    c.fusion_channels = 6;
    c.encoder_channels = {4, 8};
    c.decoder_channels = {8, 3};
    c.norm_groups = 2;
    return c;
}

struct Tiles {
    std::vector<uint8_t> rgb;
    std::vector<float> coeffs;
    engine::model::TileBatch batch(int64_t count) const { return {count, rgb, coeffs}; }
};

inline Tiles random_tiles(const engine::model::SioNetConfig& c, int64_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    Tiles t;
    t.rgb.resize(static_cast<size_t>(count * c.image_size * c.image_size * c.in_channels));
    for (uint8_t& v : t.rgb) v = static_cast<uint8_t>(rng() % 256);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    t.coeffs.resize(static_cast<size_t>(count * c.road_coefficients));
    for (float& v : t.coeffs) v = u(rng);
    return t;
}

using sio_test::TempDir;

}  // namespace sio_train::testing
