#include "engine/ops/im2col.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {
struct Push {
    uint32_t IC, H, W, OH, OW, stride, pad, in_base, in_tile_stride, in_cpitch, ld, rows, out_tile_stride;
};
constexpr uint32_t kLocal = 64;
}  // namespace

Im2col::Im2col(vk::Context& ctx, FeatureLayout input, bool p_major, uint32_t kernel_size, uint32_t out_h,
               uint32_t out_w)
    : input_(input), p_major_(p_major), kernel_size_(kernel_size), out_h_(out_h), out_w_(out_w) {
    vk::KernelDesc d;
    d.shader = std::string(detail::variant("im2col"));
    d.bindings = {vk::Binding::Storage, vk::Binding::Storage};
    d.push_bytes = sizeof(Push);
    d.local_size = {kLocal, 1, 1};
    d.spec = {input == FeatureLayout::Nhwc ? 1u : 0u, p_major ? 1u : 0u, kernel_size, div_up(out_w, 4),
              out_h * div_up(out_w, 4)};
    kernel_ = &ctx.kernels().get(d);
}

void Im2col::record(vk::Recorder& rec, const vk::BufferSlice& x, const FeatureView& v, const ConvGeometry& g,
                    uint32_t tiles, const vk::BufferSlice& out, uint32_t ld, const char* label) const {
    if (v.layout != input_) throw vk::Error("Im2col: the feature view's layout differs from the kernel's");
    const uint32_t oh = g.out_h(v.height), ow = g.out_w(v.width), P = oh * ow, K = v.channels * g.kernel * g.kernel;
    if (ld % 4 || ld < pad4(p_major_ ? K : P)) throw vk::Error("Im2col: output pitch too small or not a multiple of 4");
    const uint32_t rows = p_major_ ? P : pad4(K);
    const uint64_t need = uint64_t(tiles) * rows * ld * 4;
    if (out.size < need)
        throw vk::Error("Im2col: output buffer holds " + std::to_string(out.size) + " bytes, needs " +
                        std::to_string(need));
    if (g.kernel != kernel_size_ || oh != out_h_ || ow != out_w_)
        throw vk::Error("Im2col: the kernel was built for another kernel or map size");
    const Push p{v.channels,
                 v.height,
                 v.width,
                 oh,
                 ow,
                 g.stride,
                 g.pad,
                 v.base,
                 v.tile_stride,
                 v.cpitch,
                 ld,
                 rows,
                 p_major_ ? 0u : rows * ld};
    if (p_major_) {
        if (uint64_t(tiles) * oh > 65535) throw vk::Error("Im2col: too many tiles x rows for one dispatch");
        rec.dispatch(*kernel_, {x, out}, p, {div_up(ld / 4, kLocal), ow, tiles * oh}, label);
    } else {
        const uint64_t groups = div_up(uint64_t(rows) * oh * div_up(ow, 4), kLocal);
        if (groups > 65535 || tiles > 65535) throw vk::Error("Im2col: map too large for one dispatch");
        rec.dispatch(*kernel_, {x, out}, p, {static_cast<uint32_t>(groups), 1, tiles}, label);
    }
}

}  // namespace engine::ops
