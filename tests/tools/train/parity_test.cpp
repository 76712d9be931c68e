// The engine's forward on the Vulkan device (lavapipe in CI) and LibTorch's forward of the same weights on the same
// tiles agree on every output probability (issue: training parity).
#include "dataset.h"
#include "engine/model/weights.h"
#include "engine/session/session.h"
#include "host/world/dataset.h"
#include "host/world/town.h"
#include "vk_env.h"
#include "weights_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

namespace {

// Both forwards of the same weights on the same tiles: the engine's probabilities and the largest difference.
struct Compared {
    std::vector<float> vk_out;
    double max_diff = 0.0;
};

Compared compare_engine_with_libtorch(const engine::model::Weights& w, const engine::model::TileBatch& tiles) {
    auto model = sio_train::model_from_weights(w);
    const engine::reference::Tensor torch_out = sio_train::libtorch_forward(*model, tiles);
    engine::session::SessionOptions so;
    so.max_batch = static_cast<uint32_t>(tiles.count);
    engine::session::Session session(sio_test::context(), w, so);
    Compared c;
    c.vk_out.resize(session.output_floats(static_cast<uint32_t>(tiles.count)));
    session.run(tiles, c.vk_out);
    EXPECT_EQ(c.vk_out.size(), torch_out.data.size());
    for (size_t i = 0; i < std::min(c.vk_out.size(), torch_out.data.size()); ++i)
        c.max_diff = std::max(c.max_diff, double(std::abs(c.vk_out[i] - torch_out.data[i])));
    return c;
}

}  // namespace

TEST(Parity, EngineOnVulkanMatchesLibTorchWithin1e3) {
    const engine::model::Weights w = engine::model::random_weights(engine::model::lite_config(), 21);
    const int64_t n = 2, s = w.config.image_size;
    std::mt19937 rng(4);
    std::vector<uint8_t> rgb(size_t(n) * s * s * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = (i / 3 / s) % 64 < 32 ? static_cast<uint8_t>(rng() % 256) : 0;
    std::vector<float> coeffs{0.1f, -0.3f, 0.05f, -0.2f, 0.4f, 0.0f};
    const engine::model::TileBatch tiles{n, rgb, coeffs};
    const Compared c = compare_engine_with_libtorch(w, tiles);
    std::printf("[ info ] max |vulkan - libtorch| = %.3g over %zu probabilities\n", c.max_diff, c.vk_out.size());
    EXPECT_LE(c.max_diff, 1e-3);
}

// The shipped model (models/sio-lite.safetensors) on rendered tiles of a procedural town: the weights users run.
TEST(Parity, ShippedModelOnRenderedTilesMatchesLibTorchWithin1e3) {
    const std::string path = std::string(SIO_SOURCE_DIR) + "/models/sio-lite.safetensors";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no shipped model at " << path;
    const engine::model::Weights w = engine::model::load_weights(path);
    const std::string dir = (std::filesystem::temp_directory_path() / "sio_parity_tiles").string();
    std::filesystem::remove_all(dir);
    host::world::TownConfig tc;
    tc.seed = 11;
    tc.target_road_length_m = 600;
    host::world::Town town = host::world::generate_town(tc);
    host::world::DatasetSource src;
    src.name = "town";
    src.map = std::move(town.map);
    src.extra_surface = std::move(town.extra_surface);
    src.roads = std::move(town.roads);
    src.junctions = std::move(town.junctions);
    src.validation = true;
    host::world::DatasetConfig dc;
    dc.tiles = 4;
    host::world::write_dataset({src}, dc, dir);
    const sio_train::Dataset data(dir, "val", w.config.image_size, w.config.road_coefficients, false);
    const int64_t n = data.size(), s = w.config.image_size;
    ASSERT_EQ(n, 4);
    std::vector<uint8_t> rgb;
    std::vector<float> coeffs;
    for (int64_t i = 0; i < n; ++i) {
        const sio_train::Sample smp = data.load(i, false);
        rgb.insert(rgb.end(), smp.rgb.begin(), smp.rgb.end());
        coeffs.insert(coeffs.end(), smp.coeffs.begin(), smp.coeffs.end());
    }
    ASSERT_EQ(rgb.size(), size_t(n * s * s * 3));
    const engine::model::TileBatch tiles{n, rgb, coeffs};
    const Compared c = compare_engine_with_libtorch(w, tiles);
    const std::vector<float>& vk_out = c.vk_out;
    const double max_diff = c.max_diff;
    size_t lane_px = 0;
    for (const float p : vk_out) lane_px += p > 0.5f;
    std::printf("[ info ] shipped model: max |vulkan - libtorch| = %.3g; %zu of %zu probabilities > 0.5\n", max_diff,
                lane_px, vk_out.size());
    EXPECT_LE(max_diff, 1e-3);
    // A trained model draws lane lines on a town's roads: some pixels, but far from all (~1 % are lanes).
    EXPECT_GT(lane_px, vk_out.size() / 2000);
    EXPECT_LT(lane_px, vk_out.size() / 10);
    std::filesystem::remove_all(dir);
}
