#pragma once
// Shared fixtures for the model tests: a tiny config that runs in milliseconds and seeded random tiles.
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "engine/model/config.h"
#include "engine/model/forward.h"

namespace engine::model::testing {

// 32x32 tiles, 3 encoder blocks, a 4x4 token grid and a one-conv reducer: every code path, tiny sizes.
inline SioNetConfig tiny_config() {
    SioNetConfig c;
    c.name = "tiny";
    c.image_size = 32;
    c.patch_size = 8;
    c.width = 16;
    c.depth = 2;
    c.heads = 2;
    c.mlp_hidden = 24;
    c.reducer_convs = {{8, 1}};
    c.fusion_channels = 6;
    c.encoder_channels = {4, 8, 8};
    c.decoder_channels = {8, 4, 3};
    c.norm_groups = 2;
    return c;
}

struct Tiles {
    std::vector<uint8_t> rgb;
    std::vector<float> coeffs;
    int64_t tile_bytes = 0, tile_coeffs = 0;
    // The first `count` tiles.
    TileBatch batch(int64_t count) const {
        return {count, std::span<const uint8_t>(rgb).first(static_cast<size_t>(count * tile_bytes)),
                std::span<const float>(coeffs).first(static_cast<size_t>(count * tile_coeffs))};
    }
};

inline Tiles random_tiles(const SioNetConfig& c, int64_t count, uint32_t seed) {
    std::mt19937 rng(seed);
    Tiles t;
    t.tile_bytes = c.image_size * c.image_size * c.in_channels;
    t.tile_coeffs = c.road_coefficients;
    t.rgb.resize(static_cast<size_t>(count * c.image_size * c.image_size * c.in_channels));
    for (uint8_t& v : t.rgb) v = static_cast<uint8_t>(rng() % 256);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    t.coeffs.resize(static_cast<size_t>(count * c.road_coefficients));
    for (float& v : t.coeffs) v = u(rng);
    return t;
}

}  // namespace engine::model::testing
