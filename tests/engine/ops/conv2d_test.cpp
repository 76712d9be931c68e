#include "engine/ops/conv2d.h"
#include "engine/reference/conv2d.h"
#include "feature_views.h"
#include "op_harness.h"
#include "vk_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace engine;
namespace ref = engine::reference;
using ops::FeatureLayout;
using ops::FeatureView;
using sio_test::place;
using sio_test::random_tensor;

namespace {

struct ConvCase {
    const char* name;
    uint32_t tiles, ic, oc, h, w, kernel, stride, pad;
    FeatureLayout in_layout, out_layout;
    bool ps;
    ops::Activation act;
    ref::Activation ref_act;
    uint32_t out_extra_channels;               // the output is one part of a wider (concatenated) buffer
    ops::ConvPath path = ops::ConvPath::Auto;  // asked for; on CPU devices `expect` must be what runs
    ops::ConvPath expect = ops::ConvPath::Im2col;
    uint32_t in_extra = 3;  // the input also sits inside a wider buffer: this many more channels (4: aligned NHWC)
};

void run(const ConvCase& c, ops::Variant variant) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(c.ic * 131 + c.oc);
    const ref::Tensor x = random_tensor({c.tiles, c.ic, c.h, c.w}, rng);
    const ref::Tensor w = random_tensor({c.oc, c.ic, c.kernel, c.kernel}, rng);
    const ref::Tensor b = random_tensor({c.oc}, rng);
    ref::Tensor want = ref::conv2d(x, w, &b, c.stride, c.pad, {c.ps ? ref::Activation::none : c.ref_act});
    if (c.ps) {
        want = ref::pixel_shuffle(want, 2);
        ref::activate_inplace(want, {c.ref_act});
    }
    const uint32_t oc_out = static_cast<uint32_t>(want.dim(1)), oh = static_cast<uint32_t>(want.dim(2)),
                   ow = static_cast<uint32_t>(want.dim(3));

    ops::ConvSpec s;
    const uint32_t in_extra = c.in_extra;
    s.in.layout = c.in_layout, s.in.channels = c.ic, s.in.height = c.h, s.in.width = c.w;
    if (c.in_layout == FeatureLayout::Nchw) {
        s.in.cpitch = c.h * c.w, s.in.base = in_extra * c.h * c.w, s.in.tile_stride = (c.ic + in_extra) * c.h * c.w;
    } else {
        s.in.cpitch = c.ic + in_extra, s.in.base = in_extra, s.in.tile_stride = c.h * c.w * (c.ic + in_extra) + 8;
    }
    s.geometry = {c.kernel, c.stride, c.pad};
    s.out_channels = c.oc, s.pixel_shuffle = c.ps, s.act = c.act, s.path = c.path;
    const uint32_t ctot = oc_out + c.out_extra_channels;
    s.out.layout = c.out_layout;
    if (c.out_layout == FeatureLayout::Nchw) {
        s.out.cpitch = ops::pad4(oh * ow), s.out.base = c.out_extra_channels * s.out.cpitch,
        s.out.tile_stride = ctot * s.out.cpitch;
    } else {
        s.out.cpitch = ops::pad4(ctot), s.out.base = c.out_extra_channels, s.out.tile_stride = oh * ow * s.out.cpitch;
    }
    const ops::Conv2d conv(ctx, s, variant);
    EXPECT_EQ(static_cast<int>(conv.path()),
              static_cast<int>(variant == ops::Variant::Cpu ? c.expect : ops::ConvPath::Im2col))
        << c.name << ": not the path expected (0 auto, 1 im2col, 2 implicit, 3 direct)";
    ASSERT_EQ(conv.out_height(), oh);
    ASSERT_EQ(conv.out_width(), ow);

    const size_t in_floats = size_t(c.tiles) * s.in.tile_stride + 16,
                 out_floats = size_t(c.tiles) * s.out.tile_stride + 16;
    // The output buffer starts as -99 everywhere: inside the view it must become the reference's result, in the
    // buffer's other channels (a concatenation's other parts) stay -99; the layout's padding is not compared.
    sio_test::OpCase oc{
        std::string(c.name) + " (" + ops::variant_name(variant) + ")",
        {sio_test::floats(place(x, s.in, in_floats, 7.0f)),  // garbage outside the view must not leak in
         sio_test::floats(conv.pack_weights(w.data)), sio_test::floats(conv.pack_bias(b.data)),
         sio_test::Bytes(conv.scratch_bytes(c.tiles))},
        std::vector<float>(out_floats, -99.0f),
        place(want, s.out, out_floats, -99.0f)};
    const std::vector<float> in_view = place(ref::Tensor(want.shape, 1.0f), s.out, out_floats, 0.0f);
    FeatureView others = s.out;
    others.base = 0;
    std::vector<float> in_others(out_floats, 0.0f);
    if (c.out_extra_channels > 0)
        in_others = place(ref::Tensor({want.dim(0), int64_t(c.out_extra_channels), int64_t(oh), int64_t(ow)}, 1.0f),
                          others, out_floats, 0.0f);
    oc.bounds.resize(out_floats);
    for (size_t i = 0; i < out_floats; ++i) oc.bounds[i] = in_view[i] != 0 ? 1e-4 : in_others[i] != 0 ? 0.0 : 1e30;
    oc.record = [&](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
        conv.record(rec, in[0], in[1], in[2], in[3], out, c.tiles);
    };
    EXPECT_TRUE(sio_test::run_case(oc));
}

using P = ops::ConvPath;
const ConvCase kCases[] = {
    {"nchw s1 odd", 2, 5, 7, 13, 17, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::None,
     ref::Activation::none, 0},
    {"nchw s2 encoder", 2, 3, 16, 32, 32, 3, 2, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false,
     ops::Activation::Relu, ref::Activation::relu, 0, P::Im2col, P::Im2col},
    {"nchw->nhwc", 3, 6, 20, 8, 8, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nhwc, false, ops::Activation::Relu,
     ref::Activation::relu, 4},
    {"nhwc->nchw s2", 2, 12, 9, 16, 16, 3, 2, 1, FeatureLayout::Nhwc, FeatureLayout::Nchw, false, ops::Activation::None,
     ref::Activation::none, 5},
    {"nhwc->nhwc", 2, 8, 12, 4, 4, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false, ops::Activation::Gelu,
     ref::Activation::gelu, 0},
    {"pixel shuffle nchw", 2, 8, 12, 16, 16, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, true,
     ops::Activation::Sigmoid, ref::Activation::sigmoid, 2, P::Im2col, P::Im2col},
    {"pixel shuffle nhwc->nchw", 2, 12, 16, 6, 6, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nchw, true,
     ops::Activation::Relu, ref::Activation::relu, 3},
    {"pixel shuffle nhwc", 3, 16, 32, 4, 4, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, true,
     ops::Activation::Relu, ref::Activation::relu, 8},
    {"patch embed", 2, 3, 24, 32, 32, 4, 4, 0, FeatureLayout::Nchw, FeatureLayout::Nhwc, false, ops::Activation::None,
     ref::Activation::none, 0},
    {"implicit 3x3", 2, 5, 7, 12, 16, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::Relu,
     ref::Activation::relu, 3, P::Auto, P::Implicit},
    {"implicit 3x3 + shuffle", 3, 9, 20, 8, 4, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, true,
     ops::Activation::Sigmoid, ref::Activation::sigmoid, 1, P::Implicit, P::Implicit},
    {"1x1", 1, 7, 5, 9, 12, 1, 1, 0, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::None,
     ref::Activation::none, 0},
    // The direct kernel: stride 1 and 2, subgroups whose end lanes sit inside a row (their neighbours are fetched), rows not a multiple of its 8-row blocks, maps narrower than a
    // subgroup's 32 pixels (tasks wrap rows inside a subgroup), 4- and 8-channel blocks, several
    // uniform-buffer chunks (200 x 9 x 4 floats fill a window at 8 channels: oc 24 needs 3 dispatches; stride 2
    // takes 16-channel blocks: 100 input channels fit 18 per window, so oc 48 is 3 dispatches of 16; 232 input
    // channels fit only 7, so the blocks fall back to 4 channels).
    {"direct s1", 2, 5, 24, 13, 16, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::Relu,
     ref::Activation::relu, 3, P::Auto, P::Direct},
    {"direct s1 wide", 2, 4, 8, 9, 44, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::None,
     ref::Activation::none, 0, P::Auto, P::Direct},
    {"direct s1 narrow", 3, 6, 8, 5, 4, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::Gelu,
     ref::Activation::gelu, 0, P::Direct, P::Direct},
    {"direct s2", 2, 3, 16, 32, 40, 3, 2, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::Relu,
     ref::Activation::relu, 2, P::Auto, P::Direct},
    {"direct s2 16-channel chunks", 2, 100, 48, 16, 16, 3, 2, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false,
     ops::Activation::Relu, ref::Activation::relu, 1, P::Auto, P::Direct},
    {"direct s2 wide input", 1, 232, 16, 8, 8, 3, 2, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false,
     ops::Activation::None, ref::Activation::none, 0, P::Auto, P::Direct},
    {"direct s2 odd rows", 2, 7, 12, 23, 8, 3, 2, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false,
     ops::Activation::None, ref::Activation::none, 0, P::Auto, P::Direct},
    {"direct + shuffle", 3, 9, 20, 10, 12, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, true,
     ops::Activation::Sigmoid, ref::Activation::sigmoid, 1, P::Auto, P::Direct},
    {"direct chunks", 2, 200, 24, 9, 8, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, false, ops::Activation::Relu,
     ref::Activation::relu, 1, P::Auto, P::Direct},
    {"direct chunks + shuffle", 2, 150, 36, 6, 20, 3, 1, 1, FeatureLayout::Nchw, FeatureLayout::Nchw, true,
     ops::Activation::None, ref::Activation::none, 0, P::Auto, P::Direct},
    // The implicit GEMM over NHWC maps (pixel rows read straight from the map): stride 1 and 2, odd maps whose
    // rows end inside a subgroup, to NHWC and NCHW, through PixelShuffle to both, the input one part of a wider
    // buffer. ("nhwc->nchw s2" above, with an unaligned input, is im2col's pixel rows stored NCHW.)
    {"implicit nhwc s1", 2, 8, 12, 5, 7, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false,
     ops::Activation::Relu, ref::Activation::relu, 4, P::Auto, P::Implicit, 4},
    {"implicit nhwc s2", 3, 16, 20, 9, 6, 3, 2, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false,
     ops::Activation::None, ref::Activation::none, 0, P::Auto, P::Implicit, 4},
    {"implicit nhwc + shuffle", 2, 12, 16, 4, 4, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, true,
     ops::Activation::Relu, ref::Activation::relu, 8, P::Auto, P::Implicit, 4},
    {"implicit nhwc + shuffle -> nchw", 2, 8, 16, 6, 6, 3, 1, 1, FeatureLayout::Nhwc, FeatureLayout::Nchw, true,
     ops::Activation::Sigmoid, ref::Activation::sigmoid, 3, P::Implicit, P::Implicit, 4},
    {"implicit nhwc s2 -> nchw", 2, 8, 12, 8, 8, 3, 2, 1, FeatureLayout::Nhwc, FeatureLayout::Nchw, false,
     ops::Activation::Relu, ref::Activation::relu, 5, P::Auto, P::Implicit, 4},
    {"implicit nhwc forced im2col", 2, 8, 12, 5, 7, 3, 2, 1, FeatureLayout::Nhwc, FeatureLayout::Nhwc, false,
     ops::Activation::Relu, ref::Activation::relu, 4, P::Im2col, P::Im2col, 4},
};

}  // namespace

class ConvVariants : public ::testing::TestWithParam<ops::Variant> {};

TEST_P(ConvVariants, MatchesReferenceAcrossLayoutsStridesAndPixelShuffle) {
    for (const ConvCase& c : kCases) run(c, GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllVariants, ConvVariants, ::testing::Values(ops::Variant::Cpu, ops::Variant::Gpu),
                         [](const auto& info) { return std::string(ops::variant_name(info.param)); });
