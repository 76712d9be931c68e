#pragma once
// The patch embedding of a vision transformer: token m of tile t is W x patch_m(image_t) + bias (+ a position
// table shared by the tiles), a P x P stride-P convolution written as token rows. CPU devices read the patches
// straight from the image (an implicit GEMM: gemm_lvp's PATCH_A variant, no unfold); other devices unfold them
// (im2col.comp) and run one GEMM (gemm_tiled). Reference: reference::patch_embed (engine/reference/conv2d.h).
#include "engine/ops/gemm_kernel.h"
#include "engine/ops/im2col.h"

#include <memory>

namespace engine::ops {

struct PatchEmbedSpec {
    FeatureView image;          // NCHW; height and width multiples of patch
    uint32_t patch = 16;        // P
    uint32_t width = 0;         // token width d (output channels), % 4 == 0
    bool positions = false;     // add positions[m * width + n] to token m
    bool half_weights = false;  // weights stored as fp16 (GemmOptions::half; the unfolding path on GPUs only)
};

class PatchEmbed {
public:
    PatchEmbed(vk::Context& ctx, const PatchEmbedSpec& spec, Variant variant = Variant::Auto);

    uint32_t tokens() const { return grid_h_ * grid_w_; }  // patches per tile, row-major over the grid
    uint32_t k() const { return spec_.image.channels * spec_.patch * spec_.patch; }  // (channel, ky, kx)
    bool implicit() const { return implicit_; }    // the patches are read from the image
    uint64_t scratch_bytes(uint32_t tiles) const;  // the unfolded patches (0 when implicit)

    // weights: B [pad4(k()) x width] (row (channel, ky, kx), zero padded), bias pad4(width) floats, positions
    // tokens() x width (ignored unless spec.positions); out: tile t's tokens at rows t * out_stride / width ...,
    // pitch width; rows after tokens() in each tile's block are left alone.
    void record(vk::Recorder& rec, const vk::BufferSlice& image, const vk::BufferSlice& weights,
                const vk::BufferSlice& bias, const vk::BufferSlice& positions, const vk::BufferSlice& scratch,
                const vk::BufferSlice& out, uint32_t tiles, uint32_t out_stride,
                const char* label = "patch_embed") const;

private:
    PatchEmbedSpec spec_;
    uint32_t grid_h_, grid_w_;
    bool implicit_;
    detail::GemmKernel gemm_;
    std::unique_ptr<Im2col> unfold_;  // the unfolding path only
};

}  // namespace engine::ops
