#pragma once
// SIO-Net as recorded Vulkan work: weights packed for the engine's kernels, activations planned for max_batch
// tiles, and record() that puts the whole forward pass into one command buffer.
//
// Feature-map layouts follow the map size (see docs/design/engine-network.md): the 4x4 bottleneck is NCHW (the
// reducer's linear layer writes it directly), maps up to 8x8 are NHWC (few pixels, many channels: the GEMM's
// rows are pixels of all tiles), larger maps NCHW (many pixels, few channels), where CPU devices run the 3x3
// convolutions as direct kernels (16x16 became NCHW with them: decoder.2 3x faster, the whole lite 2-6 %).
// Concatenations are free: the encoder and the decoder write their halves of one buffer.
#include "engine/model/weights.h"
#include "engine/ops/conv2d.h"
#include "engine/ops/gemm.h"
#include "engine/ops/im2col.h"
#include "engine/ops/attention.h"
#include "engine/ops/input_prep.h"
#include "engine/ops/layernorm.h"
#include "engine/ops/patch_embed.h"
#include "engine/ops/road_tokens.h"

#include <memory>
#include <string>
#include <vector>

namespace engine::session {

class Network {
public:
    // half_weights: every GEMM weight (linear layers, convolutions) stored as fp16 (the GPU kernel family only).
    Network(vk::Context& ctx, const model::Weights& weights, uint32_t max_batch, ops::Variant variant,
            bool half_weights = false);

    // Records the forward of `tiles` tiles: bytes (uint8 RGB HWC), coeffs (3 floats a tile) -> out (NCHW).
    void record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& coeffs,
                const vk::BufferSlice& out, uint32_t tiles) const;

    const model::SioNetConfig& config() const { return config_; }
    uint64_t weight_bytes() const { return weights_.used_bytes(); }
    uint64_t activation_bytes() const { return activations_.used_bytes(); }
    double flops_per_tile() const { return flops_per_tile_; }
    ops::Variant variant() const { return variant_; }
    uint32_t out_channels() const { return static_cast<uint32_t>(config_.out_channels()); }
    uint32_t image_size() const { return static_cast<uint32_t>(config_.image_size); }

private:
    struct Linear {
        vk::BufferSlice w, b;  // w = W^T packed [pad4(in), pad4(out)]
        uint32_t in = 0, out = 0;
    };
    struct Block {
        vk::BufferSlice ln1_g, ln1_b, ln2_g, ln2_b;
        Linear qkv, proj, fc1, fc2;
    };
    struct Conv {
        std::string name;
        std::unique_ptr<ops::Conv2d> op;
        vk::BufferSlice w, b;
        uint32_t tiles_per_call = 1;             // keeps the im2col scratch within one binding's range
        uint32_t in_stride = 0, out_stride = 0;  // floats between tiles of its input and output
    };

    vk::BufferSlice put(const std::vector<float>& v);
    vk::BufferSlice put_weights(const std::vector<float>& v);  // fp16 when half_
    Linear linear(const reference::Tensor& w, const reference::Tensor& b, uint32_t in_rows, bool permute_heads_in,
                  bool permute_heads_out);
    void add_conv(const std::string& name, const ops::ConvSpec& spec, const reference::ConvWeights& w,
                  uint32_t max_batch);
    void record_linear(vk::Recorder& rec, const ops::Gemm& g, const vk::BufferSlice& a, uint32_t lda, const Linear& l,
                       const vk::BufferSlice& c, uint32_t ldc, uint32_t rows, const char* label,
                       const vk::BufferSlice* residual = nullptr) const;
    void record_conv(vk::Recorder& rec, const Conv& c, const vk::BufferSlice& x, const vk::BufferSlice& y,
                     uint32_t tiles) const;

    vk::Context& ctx_;
    model::SioNetConfig config_;
    ops::Variant variant_;
    bool half_ = false;
    vk::Arena weights_;
    vk::Arena activations_;
    double flops_per_tile_ = 0.0;

    // Dimensions.
    uint32_t d_ = 0, heads_ = 0, dh_ = 0, dhp_ = 0, dq_ = 0, hidden_ = 0, tokens_ = 0, patch_tokens_ = 0, grid_ = 0;
    uint64_t max_binding_ = 0;
    std::vector<uint32_t> concat_stride_;  // floats between tiles of each decoder input

    // Ops (pipelines live in the context's kernel cache).
    std::unique_ptr<ops::InputPrep> input_prep_;
    std::unique_ptr<ops::PatchEmbed> embed_;  // the patch embedding (its weights: patch_embed_)
    std::unique_ptr<ops::Gemm> gemm_bias_res_, gemm_bias_, gemm_bias_gelu_, gemm_fc_;
    std::unique_ptr<ops::RoadTokens> road_;
    std::unique_ptr<ops::LayerNorm> ln_;
    std::unique_ptr<ops::Attention> attention_;

    // Weights.
    Linear patch_embed_, reducer_fc_;
    vk::BufferSlice pos_, road_w_, road_b_, final_g_, final_b_;
    std::vector<Block> blocks_;
    std::vector<Conv> reducer_, encoder_, decoder_;

    // Activations (for max_batch tiles).
    vk::BufferSlice x_, patches_, h_, a_, qkv_, att_, mlp_, scratch_;
    std::vector<vk::BufferSlice> reducer_out_;
    std::vector<vk::BufferSlice> concat_;  // decoder block j's input (its first part is written by block j - 1)
};

}  // namespace engine::session
