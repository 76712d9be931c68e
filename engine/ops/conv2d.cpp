#include "engine/ops/conv2d.h"

namespace engine::ops {
namespace {
bool use_implicit(const ConvSpec& s, Variant v) {
    return s.allow_implicit && v == Variant::Cpu && s.in.layout == FeatureLayout::Nchw && s.out.layout == FeatureLayout::Nchw &&
           s.geometry.kernel == 3 && s.geometry.stride == 1 && s.geometry.pad == 1 && s.in.width % 4 == 0 &&
           s.in.cpitch % 4 == 0 && s.in.base % 4 == 0 && s.in.tile_stride % 4 == 0;
}

GemmOptions gemm_options(const ConvSpec& s, bool implicit) {
    GemmOptions o;
    o.conv3 = implicit;
    o.act = s.act;
    o.bias = true;
    o.bias_per_row = s.out.layout == FeatureLayout::Nchw;
    if (s.pixel_shuffle) o.out = s.out.layout == FeatureLayout::Nchw ? GemmOut::PixelShuffleNchw : GemmOut::PixelShuffleNhwc;
    return o;
}
}  // namespace

Conv2d::Conv2d(vk::Context& ctx, const ConvSpec& s, Variant variant)
    : spec_(s),
      implicit_(use_implicit(s, resolve(variant, ctx.info()))),
      oh_(s.geometry.out_h(s.in.height)),
      ow_(s.geometry.out_w(s.in.width)),
      pixels_(oh_ * ow_),
      k_(implicit_ ? s.in.channels * 12 : s.in.channels * s.geometry.kernel * s.geometry.kernel),
      im2col_(ctx, s.in.layout, s.out.layout == FeatureLayout::Nhwc, s.geometry.kernel, oh_, ow_),
      gemm_(ctx, gemm_options(s, implicit_), variant) {
    if (s.pixel_shuffle && s.out_channels % 4) throw vk::Error("Conv2d: PixelShuffle(2) needs out_channels % 4 == 0");
    if (s.out.layout == FeatureLayout::Nchw && (s.out.cpitch % 4 || s.out.cpitch < (s.pixel_shuffle ? 4 : 1) * pixels_))
        throw vk::Error("Conv2d: NCHW output channel pitch must be a multiple of 4 covering the map");
    if (s.out.layout == FeatureLayout::Nhwc && s.out.cpitch % 4)
        throw vk::Error("Conv2d: NHWC output pixel pitch must be a multiple of 4");
}

uint32_t Conv2d::out_height() const { return spec_.pixel_shuffle ? 2 * oh_ : oh_; }
uint32_t Conv2d::out_width() const { return spec_.pixel_shuffle ? 2 * ow_ : ow_; }
double Conv2d::flops(uint32_t tiles) const {
    return 2.0 * spec_.out_channels * double(spec_.in.channels) * spec_.geometry.kernel * spec_.geometry.kernel * pixels_ * tiles;
}

uint64_t Conv2d::scratch_bytes(uint32_t tiles) const {
    if (implicit_) return 16;
    if (spec_.out.layout == FeatureLayout::Nhwc) return uint64_t(tiles) * pixels_ * pad4(k_) * 4;
    return uint64_t(tiles) * pad4(k_) * pad4(pixels_) * 4;
}

std::vector<float> Conv2d::pack_weights(const std::vector<float>& w) const {
    const uint32_t oc = spec_.out_channels;
    if (implicit_) {  // A [OC, IC x 3 x 4]: (ic, ky, kx) with kx padded to 4
        const uint32_t ic = spec_.in.channels;
        if (w.size() != size_t(oc) * ic * 9) throw vk::Error("Conv2d: weight count does not match [OC, IC, 3, 3]");
        std::vector<float> a(size_t(oc) * k_, 0.0f);
        for (uint32_t o = 0; o < oc; ++o)
            for (uint32_t c = 0; c < ic; ++c)
                for (uint32_t ky = 0; ky < 3; ++ky)
                    for (uint32_t kx = 0; kx < 3; ++kx)
                        a[size_t(o) * k_ + (c * 3 + ky) * 4 + kx] = w[((size_t(o) * ic + c) * 3 + ky) * 3 + kx];
        return a;
    }
    if (w.size() != size_t(oc) * k_) throw vk::Error("Conv2d: weight count does not match [OC, IC, k, k]");
    if (spec_.out.layout == FeatureLayout::Nchw) {  // A [OC, pad4(K)]
        std::vector<float> a(size_t(oc) * pad4(k_), 0.0f);
        for (uint32_t o = 0; o < oc; ++o)
            for (uint32_t k = 0; k < k_; ++k) a[size_t(o) * pad4(k_) + k] = w[size_t(o) * k_ + k];
        return a;
    }
    std::vector<float> b(size_t(pad4(k_)) * pad4(oc), 0.0f);  // B [pad4(K), pad4(OC)]
    for (uint32_t o = 0; o < oc; ++o)
        for (uint32_t k = 0; k < k_; ++k) b[size_t(k) * pad4(oc) + o] = w[size_t(o) * k_ + k];
    return b;
}

std::vector<float> Conv2d::pack_bias(const std::vector<float>& bias) const {
    std::vector<float> b(pad4(spec_.out_channels), 0.0f);
    for (size_t i = 0; i < bias.size() && i < b.size(); ++i) b[i] = bias[i];
    return b;
}

void Conv2d::record(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                    const vk::BufferSlice& bias, const vk::BufferSlice& scratch, const vk::BufferSlice& y, uint32_t tiles,
                    const char* label) const {
    const FeatureView& o = spec_.out;
    GemmArgs g;
    if (implicit_) {
        g.M = spec_.out_channels, g.N = pixels_, g.K = k_;
        g.lda = k_, g.ldb = pad4(pixels_), g.ldc = o.cpitch;
        g.batch = tiles, g.stride_a = 0, g.stride_b = spec_.in.tile_stride, g.stride_c = o.tile_stride;
        g.c_base = o.base;
        g.conv_h = spec_.in.height, g.conv_w = spec_.in.width, g.conv_cpitch = spec_.in.cpitch;
        if (spec_.pixel_shuffle) g.ps_w = ow_;
        // The input view's base moves the B operand: bind x from that offset.
        const vk::BufferSlice xs = x.sub(uint64_t(spec_.in.base) * 4, x.size - uint64_t(spec_.in.base) * 4);
        gemm_.record(rec, weights, xs, bias, y, g, label);
    } else if (o.layout == FeatureLayout::Nchw) {
        im2col_.record(rec, x, spec_.in, spec_.geometry, tiles, scratch, pad4(pixels_), (std::string(label) + ".im2col").c_str());
        g.M = spec_.out_channels, g.N = pixels_, g.K = k_;
        g.lda = pad4(k_), g.ldb = pad4(pixels_), g.ldc = o.cpitch;
        g.batch = tiles, g.stride_a = 0, g.stride_b = pad4(k_) * pad4(pixels_), g.stride_c = o.tile_stride;
        g.c_base = o.base;
        if (spec_.pixel_shuffle) g.ps_w = ow_;
        gemm_.record(rec, weights, scratch, bias, y, g, label);
    } else {
        im2col_.record(rec, x, spec_.in, spec_.geometry, tiles, scratch, pad4(k_), (std::string(label) + ".im2col").c_str());
        const uint32_t out_pixels = spec_.pixel_shuffle ? 4 * pixels_ : pixels_;
        if (o.tile_stride != out_pixels * o.cpitch)
            throw vk::Error("Conv2d: an NHWC output's tiles must be contiguous (tile_stride = pixels x pitch)");
        g.M = tiles * pixels_, g.N = spec_.out_channels, g.K = k_;
        g.lda = pad4(k_), g.ldb = pad4(spec_.out_channels), g.ldc = o.cpitch;
        g.c_base = o.base;
        if (spec_.pixel_shuffle) g.ps_w = ow_, g.ps_p = pixels_;
        gemm_.record(rec, scratch, weights, bias, y, g, label);
    }
}

}  // namespace engine::ops
