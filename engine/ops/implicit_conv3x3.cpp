#include "engine/ops/implicit_conv3x3.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {

const ConvSpec& checked(const ConvSpec& s, vk::Context& ctx, Variant v) {
    if (!ImplicitConv3x3::applies(s, resolve(v, ctx.info())))
        throw vk::Error(
            "ImplicitConv3x3: needs a CPU device and a 3x3 convolution with padding 1 over an aligned NCHW "
            "map (stride 1) or an NHWC map with channels % 4 == 0 (stride 1 or 2)");
    return s;
}

}  // namespace

bool ImplicitConv3x3::applies(const ConvSpec& s, Variant v) {
    const FeatureView& i = s.in;
    const ConvGeometry& g = s.geometry;
    if (v != Variant::Cpu || g.kernel != 3 || g.pad != 1) return false;
    if (i.layout == FeatureLayout::Nchw) return g.stride == 1 && detail::nchw_aligned(s);  // weights x map
    // Map rows x weights: output pixels are the GEMM's rows.
    return (g.stride == 1 || g.stride == 2) && i.channels % 4 == 0 && i.cpitch % 4 == 0 && i.base % 4 == 0 &&
           i.tile_stride % 4 == 0;
}

ImplicitConv3x3::ImplicitConv3x3(vk::Context& ctx, const ConvSpec& s, Variant variant)
    : spec_(checked(s, ctx, variant)),
      oh_(s.geometry.out_h(s.in.height)),
      ow_(s.geometry.out_w(s.in.width)),
      pixels_(oh_ * ow_),
      k_(s.in.channels * (s.in.layout == FeatureLayout::Nhwc ? 9 : 12)),
      gemm_(ctx, detail::conv_gemm_options(s),
            s.in.layout == FeatureLayout::Nhwc ? detail::MapOperand::Nhwc3A : detail::MapOperand::Conv3B, variant) {}

std::vector<float> ImplicitConv3x3::pack_weights(const std::vector<float>& w) const {
    const uint32_t oc = spec_.out_channels, ic = spec_.in.channels;
    if (w.size() != size_t(oc) * ic * 9) throw vk::Error("ImplicitConv3x3: weight count does not match [OC, IC, 3, 3]");
    if (nhwc()) {  // B [(ky, kx, ic), pad4(OC)]
        std::vector<float> b(size_t(k_) * pad4(oc), 0.0f);
        for (uint32_t o = 0; o < oc; ++o)
            for (uint32_t c = 0; c < ic; ++c)
                for (uint32_t t = 0; t < 9; ++t)
                    b[(size_t(t) * ic + c) * pad4(oc) + o] = w[(size_t(o) * ic + c) * 9 + t];
        return b;
    }
    std::vector<float> a(size_t(oc) * k_, 0.0f);  // A [OC, IC x 3 x 4]: (ic, ky, kx) with kx padded to 4
    for (uint32_t o = 0; o < oc; ++o)
        for (uint32_t c = 0; c < ic; ++c)
            for (uint32_t ky = 0; ky < 3; ++ky)
                for (uint32_t kx = 0; kx < 3; ++kx)
                    a[size_t(o) * k_ + (c * 3 + ky) * 4 + kx] = w[((size_t(o) * ic + c) * 3 + ky) * 3 + kx];
    return a;
}

void ImplicitConv3x3::record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                             const vk::BufferSlice& bias, const vk::BufferSlice& y, uint32_t tiles,
                             const char* label) const {
    const FeatureView& i = spec_.in;
    const FeatureView& o = spec_.out;
    // The input view's base moves the map operand: bind x from that offset.
    const vk::BufferSlice xs = x.sub(uint64_t(i.base) * 4, x.size - uint64_t(i.base) * 4);
    detail::MapArgs m;
    if (nhwc()) {
        GemmArgs g = detail::pixel_row_args(spec_, oh_, ow_, tiles);
        g.K = k_;
        g.stride_a = i.tile_stride;
        m.a_h = i.height, m.a_w = i.width, m.a_pitch = i.cpitch, m.a_stride = spec_.geometry.stride, m.a_ow = ow_;
        gemm_.record(rec, xs, weights, bias, y, g, m, label);
        return;
    }
    GemmArgs g;
    g.M = spec_.out_channels, g.N = pixels_, g.K = k_;
    g.lda = k_, g.ldb = pad4(pixels_), g.ldc = o.cpitch;
    g.batch = tiles, g.stride_a = 0, g.stride_b = i.tile_stride, g.stride_c = o.tile_stride;
    g.c_base = o.base;
    if (spec_.pixel_shuffle) g.ps_w = ow_;
    m.conv_h = i.height, m.conv_w = i.width, m.conv_cpitch = i.cpitch;
    gemm_.record(rec, weights, xs, bias, y, g, m, label);
}

}  // namespace engine::ops
