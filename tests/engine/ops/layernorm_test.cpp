// ops::LayerNorm against reference::layer_norm.
#include "engine/ops/layernorm.h"

#include "engine/reference/layernorm.h"
#include "op_harness.h"

using namespace engine;
namespace ref = engine::reference;

TEST(LayerNorm, MatchesReference) {
    std::mt19937 rng(1);
    const ops::LayerNorm ln(sio_test::context(), 1e-5f);
    for (auto [rows, d] : {std::pair{1u, 4u}, {7u, 128u}, {259u, 132u}, {65u, 784u}}) {
        ref::Tensor x = sio_test::normal_tensor({rows, d}, rng, 3.0f);
        const ref::Tensor g = sio_test::normal_tensor({d}, rng), b = sio_test::normal_tensor({d}, rng);
        // A large common offset: the two-pass variance must not cancel.
        for (auto& v : x.data) v += 100.0f;
        sio_test::OpCase c{std::to_string(rows) + "x" + std::to_string(d),
                           {sio_test::floats(x.data), sio_test::floats(g.data), sio_test::floats(b.data)},
                           sio_test::zeros(x.numel()),
                           ref::layer_norm(x, g, b, 1e-5).data,
                           2e-4};
        c.record = [&, rows, d](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
            ln.record(rec, in[0], in[1], in[2], out, rows, d);
        };
        EXPECT_TRUE(sio_test::run_case(c));
    }
}

TEST(LayerNorm, ReadsAndWritesRowsWithTheirPitches) {
    // Rows of 8 channels stored 12 floats apart, written 16 apart: the padding stays as it was.
    std::mt19937 rng(5);
    const uint32_t rows = 5, d = 8, ldx = 12, ldy = 16;
    const ref::Tensor x = sio_test::normal_tensor({rows, ldx}, rng), g = sio_test::normal_tensor({d}, rng),
                      b = sio_test::normal_tensor({d}, rng);
    ref::Tensor packed({rows, d});
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t i = 0; i < d; ++i) packed.data[r * d + i] = x.data[r * ldx + i];
    const ref::Tensor y = ref::layer_norm(packed, g, b, 1e-5);
    std::vector<float> expected(rows * ldy, -7.0f);
    for (uint32_t r = 0; r < rows; ++r)
        for (uint32_t i = 0; i < d; ++i) expected[r * ldy + i] = y.data[r * d + i];
    const ops::LayerNorm ln(sio_test::context(), 1e-5f);
    sio_test::OpCase c{"pitched",
                       {sio_test::floats(x.data), sio_test::floats(g.data), sio_test::floats(b.data)},
                       std::vector<float>(rows * ldy, -7.0f),
                       expected,
                       2e-5};
    c.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        ln.record(rec, in[0], in[1], in[2], out, rows, d, ldx, ldy);
    };
    EXPECT_TRUE(sio_test::run_case(c));
}
