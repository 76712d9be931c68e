#include "engine/ops/patch_embed.h"

#include <string>

namespace engine::ops {
namespace {

// The implicit path reads 4 taps at a time from image rows: CPU devices, P % 4 == 0, the image at the slice's start
// (its GEMM has no A offset), fp32 weights.
bool reads_the_image(const PatchEmbedSpec& s, Variant v) {
    return v == Variant::Cpu && s.patch % 4 == 0 && s.image.base == 0 && !s.half_weights;
}

GemmOptions options(const PatchEmbedSpec& s) {
    GemmOptions o{Activation::None, true, false, s.positions, GemmOut::RowMajor};
    if (s.half_weights) o.half = HalfOperand::B;
    return o;
}

const PatchEmbedSpec& checked(const PatchEmbedSpec& s) {
    if (s.image.layout != FeatureLayout::Nchw || s.patch == 0 || s.image.height % s.patch || s.image.width % s.patch ||
        s.width == 0 || s.width % 4)
        throw vk::Error("PatchEmbed: an NCHW image whose sides are multiples of the patch, a token width % 4 == 0 (" +
                        std::to_string(s.image.height) + " x " + std::to_string(s.image.width) + ", patch " +
                        std::to_string(s.patch) + ", width " + std::to_string(s.width) + ")");
    return s;
}

}  // namespace

PatchEmbed::PatchEmbed(vk::Context& ctx, const PatchEmbedSpec& spec, Variant variant)
    : spec_(checked(spec)),
      grid_h_(spec.image.height / spec.patch),
      grid_w_(spec.image.width / spec.patch),
      implicit_(reads_the_image(spec, resolve(variant, ctx.info()))),
      gemm_(ctx, options(spec), implicit_ ? detail::MapOperand::PatchA : detail::MapOperand::None, variant) {
    if (!implicit_) unfold_ = std::make_unique<Im2col>(ctx, FeatureLayout::Nchw, true, spec.patch, grid_h_, grid_w_);
}

uint64_t PatchEmbed::scratch_bytes(uint32_t tiles) const {
    return implicit_ ? 0 : uint64_t(tiles) * tokens() * pad4(k()) * 4;
}

void PatchEmbed::record(vk::Recorder& rec, const vk::BufferSlice& image, const vk::BufferSlice& weights,
                        const vk::BufferSlice& bias, const vk::BufferSlice& positions, const vk::BufferSlice& scratch,
                        const vk::BufferSlice& out, uint32_t tiles, uint32_t out_stride, const char* label) const {
    GemmArgs g;
    g.M = tokens(), g.N = spec_.width, g.K = k();
    g.lda = pad4(k()), g.ldb = spec_.width, g.ldc = spec_.width;
    g.batch = tiles, g.stride_b = 0, g.stride_c = out_stride;
    g.ldr = spec_.width, g.stride_r = 0;  // one position table for every tile
    const vk::BufferSlice residual = spec_.positions ? positions : vk::BufferSlice{};
    if (implicit_) {
        g.stride_a = spec_.image.tile_stride, g.c_base = 0;
        detail::MapArgs m;
        m.conv_h = spec_.patch, m.conv_w = spec_.image.width, m.conv_cpitch = spec_.image.cpitch;
        gemm_.record(rec, image, weights, bias, out, g, m, label, residual);
        return;
    }
    unfold_->record(rec, image, spec_.image, {spec_.patch, spec_.patch, 0}, tiles, scratch, pad4(k()), "patchify");
    g.stride_a = tokens() * pad4(k());
    gemm_.record(rec, scratch, weights, bias, out, g, {}, label, residual);
}

}  // namespace engine::ops
