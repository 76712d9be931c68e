#include "engine/ops/conv2d.h"

#include "engine/ops/implicit_conv3x3.h"
#include "engine/ops/op_util.h"

#include <algorithm>

namespace engine::ops {
namespace {
constexpr uint32_t kWeightWindow =
    65536;  // the direct kernel's weight block per dispatch (a texel buffer of 4096 vec4)

using detail::nchw_aligned;

bool direct_applies(const ConvSpec& s, Variant v, const vk::DeviceInfo& info) {
    const uint32_t ow = s.geometry.out_w(s.in.width);
    return v == Variant::Cpu && nchw_aligned(s) && s.geometry.kernel == 3 && s.geometry.pad == 1 &&
           (s.geometry.stride == 1 || (s.geometry.stride == 2 && s.in.width == 2 * ow)) && ow % 4 == 0 &&
           s.out_channels % 4 == 0 && s.out.cpitch % 4 == 0 && s.out.base % 4 == 0 && s.out.tile_stride % 4 == 0 &&
           info.max_texel_buffer_elements >= kWeightWindow / 16 &&
           uint64_t(s.in.channels) * 9 * 4 * 4 <= kWeightWindow;  // at least 4 output channels per window
}

ConvPath choose(const ConvSpec& s, Variant v, const vk::DeviceInfo& info) {
    const bool direct = direct_applies(s, v, info), implicit = ImplicitConv3x3::applies(s, v);
    switch (s.path) {
        case ConvPath::Im2col: return ConvPath::Im2col;
        case ConvPath::Implicit:
            if (implicit) return ConvPath::Implicit;
            break;
        case ConvPath::Direct:
        case ConvPath::Auto: break;
    }
    if (direct) return ConvPath::Direct;
    return implicit ? ConvPath::Implicit : ConvPath::Im2col;
}

}  // namespace

namespace detail {

bool nchw_aligned(const ConvSpec& s) {
    return s.in.layout == FeatureLayout::Nchw && s.out.layout == FeatureLayout::Nchw && s.in.width % 4 == 0 &&
           s.in.cpitch % 4 == 0 && s.in.base % 4 == 0 && s.in.tile_stride % 4 == 0;
}

bool pixel_rows(const ConvSpec& s) { return s.out.layout == FeatureLayout::Nhwc || s.in.layout == FeatureLayout::Nhwc; }

GemmOptions conv_gemm_options(const ConvSpec& s) {
    GemmOptions o;
    o.act = s.act;
    o.bias = true;
    o.bias_per_row = !pixel_rows(s);
    if (s.pixel_shuffle) {
        if (!pixel_rows(s))
            o.out = GemmOut::PixelShuffleNchw;
        else
            o.out = s.out.layout == FeatureLayout::Nhwc ? GemmOut::PixelShuffleNhwc : GemmOut::PixelShuffleRowsNchw;
    } else if (pixel_rows(s) && s.out.layout == FeatureLayout::Nchw) {
        o.out = GemmOut::RowsNchw;
    }
    // The weights are B [K, OC] for pixel rows, A [OC, K] for weights x columns.
    if (s.half_weights) o.half = pixel_rows(s) ? HalfOperand::B : HalfOperand::A;
    return o;
}

GemmArgs pixel_row_args(const ConvSpec& s, uint32_t oh, uint32_t ow, uint32_t tiles) {
    const FeatureView& o = s.out;
    const uint32_t pixels = oh * ow, out_pixels = s.pixel_shuffle ? 4 * pixels : pixels;
    if (o.layout == FeatureLayout::Nhwc && o.tile_stride != out_pixels * o.cpitch)
        throw vk::Error("Conv2d: an NHWC output's tiles must be contiguous (tile_stride = pixels x pitch)");
    GemmArgs g;
    g.M = tiles * pixels, g.N = s.out_channels;
    g.ldb = pad4(s.out_channels), g.ldc = o.cpitch;
    g.c_base = o.base;
    g.ps_p = pixels;  // output pixels per tile
    if (o.layout == FeatureLayout::Nchw)
        g.stride_c = o.tile_stride;  // (PixelShuffle)RowsNchw: the tile stride, batch 1
    if (s.pixel_shuffle) g.ps_w = ow;
    return g;
}

}  // namespace detail

using detail::pixel_rows;

Conv2d::Conv2d(vk::Context& ctx, const ConvSpec& s, Variant variant)
    : spec_(s),
      path_(choose(s, resolve(variant, ctx.info()), ctx.info())),
      oh_(s.geometry.out_h(s.in.height)),
      ow_(s.geometry.out_w(s.in.width)),
      pixels_(oh_ * ow_),
      k_(s.in.channels * s.geometry.kernel * s.geometry.kernel),
      im2col_(ctx, s.in.layout, pixel_rows(s), s.geometry.kernel, oh_, ow_) {
    if (path_ == ConvPath::Im2col) gemm_.emplace(ctx, detail::conv_gemm_options(s), variant);
    if (path_ == ConvPath::Implicit) implicit_ = std::make_shared<const ImplicitConv3x3>(ctx, s, variant);
    if (s.pixel_shuffle && s.out_channels % 4) throw vk::Error("Conv2d: PixelShuffle(2) needs out_channels % 4 == 0");
    if (s.out.layout == FeatureLayout::Nchw &&
        (s.out.cpitch % 4 || s.out.cpitch < (s.pixel_shuffle ? 4 : 1) * pixels_ || s.out.tile_stride % 4 ||
         s.out.base % 4))
        throw vk::Error("Conv2d: NCHW output channel pitch must be a multiple of 4 covering the map");
    if (s.out.layout == FeatureLayout::Nhwc && s.out.cpitch % 4)
        throw vk::Error("Conv2d: NHWC output pixel pitch must be a multiple of 4");
    if (path_ == ConvPath::Direct) {
        Direct& d = direct_;
        // 8 output channels x 8 rows per invocation: 64 vec4 accumulators, 9 x 8 x 8 FMAs per 2-3 texel fetches
        // per input row, 9 x 2 weight texels per channel; best of 4/8/16 rows x 4/8 channels (engine-network.md).
        // Stride 2 reads 3 texels per input row for 1.5 output rows, so it takes 16 channels: twice the FMAs per
        // fetch (4-7 % faster on the encoder shapes, docs/BENCHMARKS.md).
        d.ocb = s.geometry.stride == 2 && s.out_channels % 16 == 0 ? 16 : s.out_channels % 8 == 0 ? 8 : 4;
        d.ry = std::min<uint32_t>(8, oh_);
        const uint32_t per_window = kWeightWindow / (s.in.channels * 9 * 4);  // >= 4 (direct_applies)
        while (d.ocb > 4 && per_window < d.ocb) d.ocb /= 2;  // a window holds at least one channel block
        d.chunk = std::min(s.out_channels, per_window / d.ocb * d.ocb);
        const uint32_t align = std::max<uint32_t>(4, static_cast<uint32_t>(ctx.info().min_buffer_alignment / 4));
        d.chunk_floats = (s.in.channels * 9 * d.chunk + align - 1) / align * align;
        d.tasks = (oh_ + d.ry - 1) / d.ry * (ow_ / 4);
        d.local = d.tasks >= 32 ? 32 : 8;
        vk::KernelDesc k;
        k.shader = std::string(s.pixel_shuffle ? detail::variant("conv2d_lvp_ps") : detail::variant("conv2d_lvp"));
        k.bindings = {vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::TexelF32x4, vk::Binding::Storage};
        k.push_bytes = 13 * 4;
        k.local_size = {d.local, 1, 1};
        k.spec = {static_cast<uint32_t>(s.act), s.geometry.stride, d.ry, d.ocb};
        d.kernel = &ctx.kernels().get(k);
    }
}

uint32_t Conv2d::out_height() const { return spec_.pixel_shuffle ? 2 * oh_ : oh_; }
uint32_t Conv2d::out_width() const { return spec_.pixel_shuffle ? 2 * ow_ : ow_; }
double Conv2d::flops(uint32_t tiles) const {
    return 2.0 * spec_.out_channels * double(spec_.in.channels) * spec_.geometry.kernel * spec_.geometry.kernel *
           pixels_ * tiles;
}

uint64_t Conv2d::scratch_bytes(uint32_t tiles) const {
    if (path_ != ConvPath::Im2col) return 16;
    if (pixel_rows(spec_)) return uint64_t(tiles) * pixels_ * pad4(k_) * 4;
    return uint64_t(tiles) * pad4(k_) * pad4(pixels_) * 4;
}

std::vector<float> Conv2d::pack_weights(const std::vector<float>& w) const {
    const uint32_t oc = spec_.out_channels;
    if (path_ == ConvPath::Direct) {  // chunks of direct_.chunk channels, each [ic][ky][kx][chunk width]
        const uint32_t ic = spec_.in.channels, chunks = (oc + direct_.chunk - 1) / direct_.chunk;
        if (w.size() != size_t(oc) * ic * 9) throw vk::Error("Conv2d: weight count does not match [OC, IC, 3, 3]");
        // The last window runs kWeightWindow bytes from the last chunk's start: the buffer covers it.
        std::vector<float> a(size_t(chunks - 1) * direct_.chunk_floats + kWeightWindow / 4, 0.0f);
        for (uint32_t k = 0; k < chunks; ++k) {
            const uint32_t o0 = k * direct_.chunk, n = std::min(direct_.chunk, oc - o0);
            float* dst = a.data() + size_t(k) * direct_.chunk_floats;
            for (uint32_t o = 0; o < n; ++o)
                for (uint32_t c = 0; c < ic; ++c)
                    for (uint32_t t = 0; t < 9; ++t)
                        dst[(size_t(c) * 9 + t) * n + o] = w[(size_t(o0 + o) * ic + c) * 9 + t];
        }
        return a;
    }
    if (path_ == ConvPath::Implicit) return implicit_->pack_weights(w);
    if (w.size() != size_t(oc) * k_) throw vk::Error("Conv2d: weight count does not match [OC, IC, k, k]");
    if (!pixel_rows(spec_)) {  // A [OC, pad4(K)]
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
                    const vk::BufferSlice& bias, const vk::BufferSlice& scratch, const vk::BufferSlice& y,
                    uint32_t tiles, const char* label) const {
    if (path_ == ConvPath::Direct) return record_direct(rec, x, weights, bias, y, tiles, label);
    if (path_ == ConvPath::Implicit) return implicit_->record(rec, x, weights, bias, y, tiles, label);
    const FeatureView& o = spec_.out;
    GemmArgs g;
    if (!pixel_rows(spec_)) {
        im2col_.record(rec, x, spec_.in, spec_.geometry, tiles, scratch, pad4(pixels_),
                       (std::string(label) + ".im2col").c_str());
        g.M = spec_.out_channels, g.N = pixels_, g.K = k_;
        g.lda = pad4(k_), g.ldb = pad4(pixels_), g.ldc = o.cpitch;
        g.batch = tiles, g.stride_a = 0, g.stride_b = pad4(k_) * pad4(pixels_), g.stride_c = o.tile_stride;
        g.c_base = o.base;
        if (spec_.pixel_shuffle) g.ps_w = ow_;
        gemm_->record(rec, weights, scratch, bias, y, g, label);
    } else {
        im2col_.record(rec, x, spec_.in, spec_.geometry, tiles, scratch, pad4(k_),
                       (std::string(label) + ".im2col").c_str());
        g = detail::pixel_row_args(spec_, oh_, ow_, tiles);
        g.K = k_, g.lda = pad4(k_);
        gemm_->record(rec, scratch, weights, bias, y, g, label);
    }
}

void Conv2d::record_direct(vk::Recorder& rec, const vk::BufferSlice& x, const vk::BufferSlice& weights,
                           const vk::BufferSlice& bias, const vk::BufferSlice& y, uint32_t tiles,
                           const char* label) const {
    struct Push {
        uint32_t IC, H, W4, x_cpitch4, x_tile4, OH, OW4, tasks, y_cpitch4, y_tile4, y_base4, oc0, ocn;
    };
    const FeatureView& i = spec_.in;
    const FeatureView& o = spec_.out;
    const Direct& d = direct_;
    const uint32_t oc = spec_.out_channels, chunks = (oc + d.chunk - 1) / d.chunk, tasks = d.tasks;
    const uint64_t in_floats = uint64_t(tiles - 1) * i.tile_stride + uint64_t(i.channels) * i.cpitch;
    if (x.size < (i.base + in_floats) * 4) throw vk::Error("Conv2d: the input is smaller than its view");
    const uint32_t out_plane = spec_.pixel_shuffle ? 4 * pixels_ : pixels_;
    const uint32_t out_channels = spec_.pixel_shuffle ? oc / 4 : oc;
    const uint64_t out_floats =
        o.base + uint64_t(tiles - 1) * o.tile_stride + uint64_t(out_channels - 1) * o.cpitch + out_plane;
    if (y.size < out_floats * 4) throw vk::Error("Conv2d: the output is smaller than its view");
    if (weights.size < (uint64_t(chunks - 1) * d.chunk_floats * 4 + kWeightWindow))
        throw vk::Error("Conv2d: packed weights too short");
    const vk::BufferSlice xs = x.sub(uint64_t(i.base) * 4, x.size - uint64_t(i.base) * 4);
    for (uint32_t k = 0; k < chunks; ++k) {
        const uint32_t oc0 = k * d.chunk, n = std::min(d.chunk, oc - oc0);
        const Push p{i.channels, i.height, i.width / 4,  i.cpitch / 4,      i.tile_stride / 4, oh_,
                     ow_ / 4,    tasks,    o.cpitch / 4, o.tile_stride / 4, o.base / 4,        oc0,
                     n};
        const vk::BufferSlice w = weights.sub(uint64_t(k) * d.chunk_floats * 4, kWeightWindow);
        // Chunks write disjoint channels: only the first waits for earlier dispatches.
        rec.dispatch(*d.kernel, {xs, w, bias, y}, p, {div_up(tasks, d.local), n / d.ocb, tiles}, label, k > 0);
    }
}

}  // namespace engine::ops
