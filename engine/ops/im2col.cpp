#include "engine/ops/im2col.h"

namespace engine::ops {
namespace {
struct Push {
    uint32_t IC, H, W, OH, OW, KS, stride, pad, in_base, in_tile_stride, in_cpitch, ld4, rows, out_tile_stride4;
};
}  // namespace

Im2col::Im2col(vk::Context& ctx, FeatureLayout input, bool p_major) : input_(input), p_major_(p_major) {
    vk::KernelDesc d;
    d.shader = "im2col";
    d.bindings = {vk::Binding::Storage, vk::Binding::Storage};
    d.push_bytes = sizeof(Push);
    d.local_size = {64, 1, 1};
    d.spec = {input == FeatureLayout::Nhwc ? 1u : 0u, p_major ? 1u : 0u};
    kernel_ = &ctx.kernels().get(d);
}

void Im2col::record(vk::Recorder& rec, const vk::BufferSlice& x, const FeatureView& v, const ConvGeometry& g,
                    uint32_t tiles, const vk::BufferSlice& out, uint32_t ld, const char* label) const {
    if (v.layout != input_) throw vk::Error("Im2col: the feature view's layout differs from the kernel's");
    const uint32_t oh = g.out_h(v.height), ow = g.out_w(v.width), P = oh * ow, K = v.channels * g.kernel * g.kernel;
    if (ld % 4 || ld < pad4(p_major_ ? K : P)) throw vk::Error("Im2col: output pitch too small or not a multiple of 4");
    const uint32_t rows = p_major_ ? P : pad4(K);
    const uint64_t need = uint64_t(tiles) * rows * ld * 4;
    if (out.size < need) throw vk::Error("Im2col: output buffer holds " + std::to_string(out.size) + " bytes, needs " + std::to_string(need));
    const Push p{v.channels, v.height, v.width, oh, ow, g.kernel, g.stride, g.pad, v.base, v.tile_stride, v.cpitch,
                 ld / 4, rows, p_major_ ? 0u : rows * ld / 4};
    rec.dispatch(*kernel_, {x, out}, p, {div_up(ld / 4, 64), rows, tiles}, label);
}

}  // namespace engine::ops
