// ops::InputPrep: bytes / 255, minus the mean, over the standard deviation, from HWC bytes into CHW planes.
#include "engine/ops/input_prep.h"

#include "op_harness.h"

using namespace engine;

TEST(InputPrep, NormalizesBytesIntoPlanes) {
    const float mean[3] = {0.5f, 0.25f, 0.0f}, sd[3] = {0.5f, 2.0f, 1.0f};
    const ops::InputPrep prep(sio_test::context(), {mean[0], mean[1], mean[2]}, {sd[0], sd[1], sd[2]});
    // 37 pixels: the byte-by-byte form; 64: whole words (4 pixels per invocation), as every real tile.
    for (const uint32_t pixels : {37u, 64u}) {
        const uint32_t tiles = 2;
        sio_test::Bytes bytes(pixels * tiles * 3);
        for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>((i * 37) % 256);
        std::vector<float> expected(pixels * tiles * 3);
        for (uint32_t t = 0; t < tiles; ++t)
            for (uint32_t c = 0; c < 3; ++c)
                for (uint32_t p = 0; p < pixels; ++p)
                    expected[(t * 3 + c) * pixels + p] = (bytes[(t * pixels + p) * 3 + c] / 255.0f - mean[c]) / sd[c];
        sio_test::OpCase c{
            std::to_string(pixels) + " pixels", {bytes}, sio_test::zeros(expected.size()), expected, 1e-6};
        c.record = [&, pixels](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
            prep.record(rec, in[0], out, pixels, tiles);
        };
        EXPECT_TRUE(sio_test::run_case(c));
    }
}
