// Network::record: the whole SIO-Net forward as one sequence of dispatches.
#include "engine/session/network.h"

#include "engine/session/session.h"

#include <algorithm>

namespace engine::session {

using ops::pad4;

void Network::record_linear(vk::Recorder& rec, const ops::Gemm& g, const vk::BufferSlice& a, uint32_t lda,
                            const Linear& l, const vk::BufferSlice& c, uint32_t ldc, uint32_t rows, const char* label,
                            const vk::BufferSlice* residual) const {
    // Rows in chunks that keep every storage binding within the device's range (the paper preset's MLP at
    // batch 4 is 205 MB); a multiple of 64 rows keeps the sub-slice offsets aligned.
    const uint64_t row_bytes = uint64_t(std::max(lda, ldc)) * 4;
    uint32_t chunk = static_cast<uint32_t>(std::min<uint64_t>(rows, max_binding_ / row_bytes));
    if (chunk < rows) chunk = std::max<uint32_t>(64, chunk / 64 * 64);
    for (uint32_t r0 = 0; r0 < rows; r0 += chunk) {
        const uint32_t n = std::min(chunk, rows - r0);
        ops::GemmArgs args;
        args.M = n, args.N = l.out, args.K = l.in;
        args.lda = lda, args.ldb = pad4(l.out), args.ldc = ldc;
        const vk::BufferSlice ca = a.sub(uint64_t(r0) * lda * 4, uint64_t(n) * lda * 4);
        const vk::BufferSlice cc = c.sub(uint64_t(r0) * ldc * 4, uint64_t(n) * ldc * 4);
        const vk::BufferSlice cr =
            residual ? residual->sub(uint64_t(r0) * ldc * 4, uint64_t(n) * ldc * 4) : vk::BufferSlice{};
        g.record(rec, ca, l.w, l.b, cc, args, label, cr);
    }
}

void Network::record_conv(vk::Recorder& rec, const Conv& c, const vk::BufferSlice& x, const vk::BufferSlice& y,
                          uint32_t tiles) const {
    // Tiles in groups whose im2col fits one binding; each group reads and writes its tiles through offsets.
    for (uint32_t t0 = 0; t0 < tiles; t0 += c.tiles_per_call) {
        const uint32_t n = std::min(c.tiles_per_call, tiles - t0);
        if (t0 == 0 && n == tiles) {
            c.op->record(rec, x, c.w, c.b, scratch_, y, n, c.name.c_str());
        } else {
            // Conv2d reads tile t of its views at tile_stride * t: shifting the slices by whole tiles is exact.
            const uint64_t xo = uint64_t(t0) * c.in_stride * 4, yo = uint64_t(t0) * c.out_stride * 4;
            c.op->record(rec, x.sub(xo, x.size - xo), c.w, c.b, scratch_, y.sub(yo, y.size - yo), n, c.name.c_str());
        }
    }
}

void Network::record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& coeffs,
                     const vk::BufferSlice& out, uint32_t tiles) const {
    const model::SioNetConfig& c = config_;
    const uint32_t S = static_cast<uint32_t>(c.image_size), B = static_cast<uint32_t>(c.encoder_channels.size());
    const uint32_t rows = tiles * tokens_;
    input_prep_->record(rec, bytes, x_, S * S, tiles);
    // Convolutional encoder E_c first, while the prepared image is still in cache: after the transformer it came
    // from memory and cnn_enc.0 (3 input channels, little arithmetic per fetched row) waited on it - 6.2 -> 4.5 ms
    // at batch 8 (docs/design/engine-network.md "Order of the forward"). Its outputs wait in the concat buffers.
    for (uint32_t i = 0; i < B; ++i)
        record_conv(rec, encoder_[i], i == 0 ? x_ : concat_[B - i], concat_[B - 1 - i], tiles);

    // Transformer encoder E_t.
    embed_->record(rec, x_, patch_embed_.w, patch_embed_.b, pos_, patches_, h_, tiles, tokens_ * d_);
    road_->record(rec, coeffs, road_w_, road_b_, h_, d_, patch_tokens_, tokens_, tiles);
    for (const Block& b : blocks_) {
        ln_->record(rec, h_, b.ln1_g, b.ln1_b, a_, rows, d_);
        record_linear(rec, *gemm_bias_, a_, d_, b.qkv, qkv_, 3 * dq_, rows, "attn.in_proj");
        attention_->record(rec, qkv_, att_, tokens_, dq_, heads_, tiles);
        record_linear(rec, *gemm_bias_res_, att_, dq_, b.proj, h_, d_, rows, "attn.out_proj", &h_);
        ln_->record(rec, h_, b.ln2_g, b.ln2_b, a_, rows, d_);
        record_linear(rec, *gemm_bias_gelu_, a_, d_, b.fc1, mlp_, pad4(hidden_), rows, "mlp.fc1");
        record_linear(rec, *gemm_bias_res_, mlp_, pad4(hidden_), b.fc2, h_, d_, rows, "mlp.fc2", &h_);
    }
    const vk::BufferSlice* tokens = &h_;
    if (c.final_norm) {
        ln_->record(rec, h_, final_g_, final_b_, a_, rows, d_);
        tokens = &a_;
    }

    // Reducer: convs on the token grid, flatten, linear -> the first part of decoder block 0's input.
    const vk::BufferSlice* in = tokens;
    for (size_t i = 0; i < reducer_.size(); ++i) {
        record_conv(rec, reducer_[i], *in, reducer_out_[i], tiles);
        in = &reducer_out_[i];
    }
    {
        const uint32_t feat = reducer_fc_.in;
        const uint32_t ld0 = concat_stride_[0];
        ops::GemmArgs g;
        g.M = tiles, g.N = reducer_fc_.out, g.K = feat;
        g.lda = pad4(feat), g.ldb = pad4(reducer_fc_.out), g.ldc = ld0;
        gemm_fc_->record(rec, *in, reducer_fc_.w, reducer_fc_.b, concat_[0], g, "reducer.fc");
    }

    // The decoder.
    for (uint32_t j = 0; j < B; ++j)
        record_conv(rec, decoder_[j], concat_[j], j + 1 == B ? out : concat_[j + 1], tiles);
}

}  // namespace engine::session
