// ops::ImplicitConv3x3 against reference::conv2d: both forms (weights x an NCHW map; NHWC map rows x weights),
// stride 1 and 2, through PixelShuffle, the input and the output parts of wider buffers; and where it refuses.
#include "engine/ops/implicit_conv3x3.h"
#include "engine/reference/conv2d.h"
#include "feature_views.h"
#include "op_harness.h"
#include "vk_env.h"

#include <gtest/gtest.h>

using namespace engine;
namespace ref = engine::reference;
using ops::FeatureLayout;

namespace {

struct Case {
    const char* name;
    uint32_t tiles, ic, oc, h, w, stride;
    FeatureLayout in_layout, out_layout;
    bool ps;
};

// The output's place in its buffer: after 3 other channels (NCHW), or 4 (NHWC: pixel rows are stored as vec4s).
uint32_t out_extra(const Case& c) { return c.out_layout == FeatureLayout::Nchw ? 3 : 4; }

// The spec of a case (oh x ow x oc_out: the output after any PixelShuffle): the input after 4 other channels of
// its buffer, the output after out_extra.
ops::ConvSpec spec_of(const Case& c, uint32_t oh, uint32_t ow, uint32_t oc_out) {
    ops::ConvSpec s;
    s.in.layout = c.in_layout, s.in.channels = c.ic, s.in.height = c.h, s.in.width = c.w;
    if (c.in_layout == FeatureLayout::Nchw)
        s.in.cpitch = c.h * c.w, s.in.base = 4 * c.h * c.w, s.in.tile_stride = (c.ic + 4) * c.h * c.w;
    else
        s.in.cpitch = c.ic + 4, s.in.base = 4, s.in.tile_stride = c.h * c.w * (c.ic + 4) + 8;
    s.geometry = {3, c.stride, 1};
    s.out_channels = c.oc, s.pixel_shuffle = c.ps, s.act = ops::Activation::Relu;
    s.out.layout = c.out_layout;
    if (c.out_layout == FeatureLayout::Nchw)
        s.out.cpitch = ops::pad4(oh * ow), s.out.base = 3 * s.out.cpitch,
        s.out.tile_stride = (oc_out + 3) * s.out.cpitch;
    else
        s.out.cpitch = ops::pad4(oc_out + 4), s.out.base = 4, s.out.tile_stride = oh * ow * s.out.cpitch;
    return s;
}

void run(const Case& c) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(c.ic * 37 + c.oc);
    const ref::Tensor x = sio_test::random_tensor({c.tiles, c.ic, c.h, c.w}, rng);
    const ref::Tensor w = sio_test::random_tensor({c.oc, c.ic, 3, 3}, rng);
    const ref::Tensor b = sio_test::random_tensor({c.oc}, rng);
    ref::Tensor want = ref::conv2d(x, w, &b, c.stride, 1, {c.ps ? ref::Activation::none : ref::Activation::relu});
    if (c.ps) {
        want = ref::pixel_shuffle(want, 2);
        ref::activate_inplace(want, {ref::Activation::relu});
    }
    const auto oc_out = static_cast<uint32_t>(want.dim(1)), oh = static_cast<uint32_t>(want.dim(2)),
               ow = static_cast<uint32_t>(want.dim(3));
    const ops::ConvSpec s = spec_of(c, oh, ow, oc_out);
    ASSERT_TRUE(ops::ImplicitConv3x3::applies(s, ops::Variant::Cpu)) << c.name;
    const ops::ImplicitConv3x3 conv(ctx, s, ops::Variant::Cpu);
    EXPECT_EQ(conv.k(), c.ic * (c.in_layout == FeatureLayout::Nhwc ? 9u : 12u));
    const size_t in_floats = size_t(c.tiles) * s.in.tile_stride + 16,
                 out_floats = size_t(c.tiles) * s.out.tile_stride + 16;
    std::vector<float> bias(ops::pad4(c.oc), 0.0f);
    std::copy(b.data.begin(), b.data.end(), bias.begin());
    // Inside the output view: the reference; elsewhere in the buffer (the other channels): untouched (-99).
    sio_test::OpCase oc{std::string(c.name),
                        {sio_test::floats(sio_test::place(x, s.in, in_floats, 7.0f)),
                         sio_test::floats(conv.pack_weights(w.data)), sio_test::floats(bias)},
                        std::vector<float>(out_floats, -99.0f),
                        sio_test::place(want, s.out, out_floats, -99.0f)};
    const std::vector<float> in_view = sio_test::place(ref::Tensor(want.shape, 1.0f), s.out, out_floats, 0.0f);
    ops::FeatureView others = s.out;
    others.base = 0;
    const std::vector<float> in_others = sio_test::place(
        ref::Tensor({want.dim(0), int64_t(out_extra(c)), int64_t(oh), int64_t(ow)}, 1.0f), others, out_floats, 0.0f);
    oc.bounds.resize(out_floats);
    for (size_t i = 0; i < out_floats; ++i) oc.bounds[i] = in_view[i] != 0 ? 1e-4 : in_others[i] != 0 ? 0.0 : 1e30;
    oc.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        conv.record(rec, in[0], in[1], in[2], out, c.tiles);
    };
    EXPECT_TRUE(sio_test::run_case(oc));
}

}  // namespace

TEST(ImplicitConv3x3, MatchesTheReferenceInBothForms) {
    const Case cases[] = {
        {"nchw s1", 2, 5, 7, 12, 16, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false},
        {"nchw s1 + shuffle", 3, 9, 20, 8, 4, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, true},
        {"nhwc s1 -> nhwc", 2, 8, 12, 5, 7, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false},
        {"nhwc s2 -> nhwc", 3, 16, 20, 9, 6, 2, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false},
        {"nhwc s2 -> nchw", 2, 8, 12, 8, 8, 2, FeatureLayout::Nhwc, FeatureLayout::Nchw, false},
        {"nhwc + shuffle -> nchw", 2, 8, 16, 6, 6, 1, FeatureLayout::Nhwc, FeatureLayout::Nchw, true},
    };
    for (const Case& c : cases) run(c);
}

TEST(ImplicitConv3x3, RefusesWhatItCannotRead) {
    const Case nchw{"nchw", 1, 4, 8, 8, 8, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false};
    const ops::ConvSpec ok = spec_of(nchw, 8, 8, 8);
    EXPECT_TRUE(ops::ImplicitConv3x3::applies(ok, ops::Variant::Cpu));
    EXPECT_FALSE(ops::ImplicitConv3x3::applies(ok, ops::Variant::Gpu));  // gemm_tiled has no map operand
    ops::ConvSpec s = ok;
    s.geometry.stride = 2;  // the NCHW form reads stride 1 only
    EXPECT_FALSE(ops::ImplicitConv3x3::applies(s, ops::Variant::Cpu));
    s = ok;
    s.geometry = {5, 1, 2};
    EXPECT_FALSE(ops::ImplicitConv3x3::applies(s, ops::Variant::Cpu));
    s = ok;
    s.in.width = 6, s.in.cpitch = 48;  // rows read 4 pixels at a time
    EXPECT_FALSE(ops::ImplicitConv3x3::applies(s, ops::Variant::Cpu));
    const Case nhwc{"nhwc", 1, 6, 8, 8, 8, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false};
    EXPECT_FALSE(ops::ImplicitConv3x3::applies(spec_of(nhwc, 8, 8, 8), ops::Variant::Cpu));  // channels % 4
    EXPECT_THROW(ops::ImplicitConv3x3(sio_test::context(), spec_of(nhwc, 8, 8, 8), ops::Variant::Cpu), vk::Error);
}
