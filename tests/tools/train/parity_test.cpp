// The engine's forward on the Vulkan device (lavapipe in CI) and LibTorch's forward of the same weights on the same
// tiles agree on every output probability (issue: training parity).
#include "engine/session/session.h"
#include "vk_env.h"
#include "weights_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

TEST(Parity, EngineOnVulkanMatchesLibTorchWithin1e3) {
    const engine::model::Weights w = engine::model::random_weights(engine::model::lite_config(), 21);
    const int64_t n = 2, s = w.config.image_size;
    std::mt19937 rng(4);
    std::vector<uint8_t> rgb(size_t(n) * s * s * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = (i / 3 / s) % 64 < 32 ? static_cast<uint8_t>(rng() % 256) : 0;
    std::vector<float> coeffs{0.1f, -0.3f, 0.05f, -0.2f, 0.4f, 0.0f};
    const engine::model::TileBatch tiles{n, rgb, coeffs};

    auto model = sio_train::model_from_weights(w);
    const engine::reference::Tensor torch_out = sio_train::libtorch_forward(*model, tiles);

    engine::session::SessionOptions so;
    so.max_batch = static_cast<uint32_t>(n);
    engine::session::Session session(sio_test::context(), w, so);
    std::vector<float> vk_out(session.output_floats(static_cast<uint32_t>(n)));
    session.run(tiles, vk_out);
    ASSERT_EQ(vk_out.size(), torch_out.data.size());
    double max_diff = 0.0;
    for (size_t i = 0; i < vk_out.size(); ++i) max_diff = std::max(max_diff, double(std::abs(vk_out[i] - torch_out.data[i])));
    std::printf("[ info ] max |vulkan - libtorch| = %.3g over %zu probabilities\n", max_diff, vk_out.size());
    EXPECT_LE(max_diff, 1e-3);
}
