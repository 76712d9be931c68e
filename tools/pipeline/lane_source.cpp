#include "lane_source.h"

#include "device_options.h"

#include "files.h"
#include "engine/model/weights.h"
#include "engine/ops/variant.h"
#include "engine/session/session.h"
#include "engine/vk/context.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>

namespace pipeline {
namespace {

class NetworkSource final : public LaneSource {
public:
    NetworkSource(const std::string& weights_path, uint32_t batch, const std::string& device, bool validation,
                  bool fp16) {
        const engine::vk::ContextOptions o = context_options(device, validation);
        try {
            weights_ = engine::model::load_weights(weights_path);
        } catch (const std::exception& e) { throw InputError(e.what()); }
        // Any preset runs in the engine, but the pipeline cuts 256 x 256 RGB tiles with 3 road coefficients and
        // reads 3 lane classes.
        const auto& cfg = weights_.config;
        if (cfg.image_size != 256 || cfg.in_channels != 3 || cfg.out_channels() != 3 || cfg.road_coefficients != 3)
            throw InputError(weights_path + ": weights of preset '" + cfg.name + "' take " +
                             std::to_string(cfg.image_size) + " px tiles with " + std::to_string(cfg.in_channels) +
                             " channels and give " + std::to_string(cfg.out_channels()) +
                             " classes; the pipeline needs 256 px RGB tiles and 3 classes");
        ctx_ = std::make_unique<engine::vk::Context>(o);
        if (fp16 && engine::ops::resolve(engine::ops::Variant::Auto, ctx_->info()) == engine::ops::Variant::Cpu)
            throw InputError("--fp16-weights is for GPU devices; '" + ctx_->info().name +
                             "' runs the CPU kernels, where fp32 is faster");
        engine::session::SessionOptions so;
        so.max_batch = batch;
        so.half_weights = fp16;
        session_ = std::make_unique<engine::session::Session>(*ctx_, weights_, so);
        describe_ = "SIO-Net " + weights_.config.name + " (" + weights_path + ") on " + ctx_->info().name +
                    (fp16 ? ", fp16 weights" : "");
    }
    void infer(const std::vector<TileInput>& tiles, std::vector<uint8_t>& out) override {
        const size_t px = 256 * 256;
        std::vector<uint8_t> rgb;
        std::vector<float> coeffs, probs;
        for (size_t i0 = 0; i0 < tiles.size(); i0 += session_->max_batch()) {
            const size_t n = std::min<size_t>(session_->max_batch(), tiles.size() - i0);
            rgb.clear();
            coeffs.clear();
            for (size_t i = i0; i < i0 + n; ++i) {
                rgb.insert(rgb.end(), tiles[i].rgb.begin(), tiles[i].rgb.end());
                coeffs.insert(coeffs.end(), tiles[i].coeffs.begin(), tiles[i].coeffs.end());
            }
            probs.resize(session_->output_floats(static_cast<uint32_t>(n)));
            session_->run({static_cast<int64_t>(n), rgb, coeffs}, probs);
            for (size_t k = 0; k < n * 3 * px; ++k)
                out.push_back(static_cast<uint8_t>(std::lround(std::clamp(probs[k], 0.0f, 1.0f) * 255.0f)));
        }
    }
    std::string describe() const override { return describe_; }
    uint32_t max_batch() const override { return session_->max_batch(); }

private:
    engine::model::Weights weights_;
    std::unique_ptr<engine::vk::Context> ctx_;
    std::unique_ptr<engine::session::Session> session_;
    std::string describe_;
};

class OracleSource final : public LaneSource {
public:
    explicit OracleSource(const host::hdmap::Map& map) : index_(map) {}
    void infer(const std::vector<TileInput>& tiles, std::vector<uint8_t>& out) override {
        for (const TileInput& t : tiles) {
            const cv::Mat label = host::hdmap::rasterize_lanes(index_, t.geometry);  // CV_8UC3 0/1, HWC
            const int hw = label.rows * label.cols;
            const size_t base = out.size();
            out.resize(base + size_t(3) * hw);
            for (int y = 0; y < label.rows; ++y)
                for (int x = 0; x < label.cols; ++x) {
                    const cv::Vec3b v = label.at<cv::Vec3b>(y, x);
                    for (int c = 0; c < 3; ++c) out[base + size_t(c) * hw + y * label.cols + x] = v[c] ? 255 : 0;
                }
        }
    }
    std::string describe() const override { return "ground-truth lane images (oracle)"; }
    uint32_t max_batch() const override { return 64; }

private:
    host::hdmap::SegmentIndex index_;
};

}  // namespace

std::string shipped_weights() {
    if (const char* env = std::getenv("SIO_WEIGHTS"); env && *env) return env;
    const std::filesystem::path p = std::filesystem::path(SIO_MODEL_DIR) / "sio-lite.safetensors";
    return std::filesystem::exists(p) ? p.string() : std::string();
}

std::unique_ptr<LaneSource> make_network_source(const std::string& weights, uint32_t batch, const std::string& device,
                                                bool validation, bool fp16_weights) {
    return std::make_unique<NetworkSource>(weights, batch, device, validation, fp16_weights);
}

std::unique_ptr<LaneSource> make_oracle_source(const host::hdmap::Map& ground_truth) {
    return std::make_unique<OracleSource>(ground_truth);
}

}  // namespace pipeline
