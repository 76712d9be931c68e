// SIO-Net on the device the runtime picks: tiles/s of the whole forward at several batch sizes, effective
// GFLOP/s, device memory per tile in flight, and per-layer-type GFLOP/s from device timestamps.
// Run: build/bench/engine/bench_network [--preset lite|paper] [--batches 1,4,8,16] [--reps 3] [--json out.json]
#include "engine/model/params.h"
#include "engine/session/session.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

using namespace engine;

namespace {

// Which count_flops() category a dispatch label belongs to (im2col and norms carry no FLOPs of their own).
std::string category(const std::string& label) {
    auto starts = [&](const char* p) { return label.rfind(p, 0) == 0; };
    auto ends = [&](const char* s) {
        return label.size() >= std::string(s).size() &&
               label.compare(label.size() - std::string(s).size(), std::string::npos, s) == 0;
    };
    if (ends(".im2col") || label == "patchify") return "im2col";
    if (label == "patch_embed") return "patch_embed";
    if (starts("attn.")) return "attn_proj";
    if (label == "attention") return "attention";
    if (starts("mlp.")) return "mlp";
    if (starts("reducer.convs")) return "reducer_conv";
    if (label == "reducer.fc") return "reducer_fc";
    if (starts("cnn_enc")) return "encoder_conv";
    if (starts("decoder")) return "decoder_up";
    return label;  // layernorm, road_tokens, input_prep
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    std::string preset = "lite", json_path;
    std::vector<uint32_t> batches{1, 4, 8, 16};
    int reps = 3;
    bool verbose = false, half = false;
    ops::Variant variant = ops::Variant::Auto;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--preset")
            preset = v;
        else if (k == "--reps")
            reps = std::stoi(v);
        else if (k == "--json")
            json_path = v;
        else if (k == "--verbose")
            verbose = v == "1";
        else if (k == "--fp16-weights")
            half = v == "1";
        else if (k == "--kernels") {
            const auto parsed = ops::parse_variant(v);
            if (!parsed) {
                std::fprintf(stderr, "--kernels: expected auto, cpu or gpu, not %s\n", v.c_str());
                return 2;
            }
            variant = *parsed;
        } else if (k == "--batches") {
            batches.clear();
            std::stringstream ss(v);
            for (std::string t; std::getline(ss, t, ',');) batches.push_back(static_cast<uint32_t>(std::stoul(t)));
        } else {
            std::fprintf(stderr, "unknown option %s\n", k.c_str());
            return 2;
        }
    }
    vk::Context ctx(vk::ContextOptions::from_env());
    const model::Weights w = model::random_weights(model::preset(preset), 1);
    const auto flops = model::count_flops(w.config);
    const double per_tile = model::total(flops);
    std::printf("device: %s\npreset: %s, %.3f GFLOP per tile\n", ctx.info().name.c_str(), preset.c_str(),
                per_tile * 1e-9);
    nlohmann::json out = {{"device", ctx.info().name}, {"preset", preset}, {"gflop_per_tile", per_tile * 1e-9}};
    const uint32_t max_b = *std::max_element(batches.begin(), batches.end());
    std::mt19937 rng(3);
    std::vector<uint8_t> rgb(size_t(max_b) * w.config.image_size * w.config.image_size * 3);
    for (auto& b : rgb) b = static_cast<uint8_t>(rng() & 0xff);
    std::vector<float> coeffs(max_b * 3, 0.1f);

    std::printf(
        "\n| batch | ms per batch | tiles/s | effective GFLOP/s | device MiB per tile |\n|---|---|---|---|---|\n");
    std::map<std::string, double> cat_ms;
    uint32_t timed_batch = 0;
    for (uint32_t b : batches) {
        session::SessionOptions so;
        so.max_batch = b;
        so.timestamps = true;
        so.variant = variant;
        so.half_weights = half;
        session::Session s(ctx, w, so);
        const model::TileBatch tiles{
            b, std::span<const uint8_t>(rgb.data(), size_t(b) * w.config.image_size * w.config.image_size * 3),
            std::span<const float>(coeffs.data(), b * 3)};
        std::vector<float> result(s.output_floats(b));
        s.run(tiles, result);  // warm-up: records the command buffer
        std::vector<double> ms;
        std::map<std::string, std::vector<double>> rep_ms;  // per category, one sum per rep
        for (int r = 0; r < reps; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            s.run(tiles, result);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            std::map<std::string, double> sums;
            for (const auto& t : s.timings()) sums[category(t.layer)] += t.device_ms;
            for (const auto& [cat, t] : sums) rep_ms[cat].push_back(t);
        }
        const double m = median(ms), tps = b * 1e3 / m;
        const double mib_per_tile = double(s.activation_bytes()) / b / (1 << 20);
        std::printf("| %u | %.1f | %.2f | %.1f | %.1f |\n", b, m, tps, per_tile * tps * 1e-9, mib_per_tile);
        out["batches"].push_back({{"batch", b},
                                  {"ms", m},
                                  {"tiles_per_s", tps},
                                  {"gflops", per_tile * tps * 1e-9},
                                  {"device_mib_per_tile", mib_per_tile},
                                  {"weights_mib", double(s.weight_bytes()) / (1 << 20)}});
        if (b == 8 || timed_batch == 0) {  // per-layer figures at batch 8 (or the first batch): medians over the reps
            cat_ms.clear();
            for (const auto& [cat, v] : rep_ms) cat_ms[cat] = median(v);
            if (verbose)
                for (const auto& t : s.timings()) std::printf("  %-28s %8.3f ms\n", t.layer.c_str(), t.device_ms);
            timed_batch = b;
        }
    }
    std::printf("\nper layer type at batch %u (device timestamps, medians of %d runs):\n", timed_batch, reps);
    std::printf("| layer type | device ms | GFLOP/s |\n|---|---|---|\n");
    // Device ms and GFLOP/s of a set of categories at the timed batch (0 GFLOP/s where no FLOPs are counted).
    auto figures = [&](const std::vector<std::string>& cats) {
        double f = 0, t = 0;
        for (const auto& c : cats) {
            const auto it = flops.find(c);
            const auto jt = cat_ms.find(c);
            if (it != flops.end()) f += it->second;
            if (jt != cat_ms.end()) t += jt->second;
        }
        return std::pair{t, t > 0 && f > 0 ? f * timed_batch / (t * 1e-3) * 1e-9 : 0.0};
    };
    for (const auto& [cat, t] : cat_ms) {
        const double gf = figures({cat}).second;
        std::printf("| %s | %.2f | %s |\n", cat.c_str(), t, gf > 0 ? std::to_string(gf).substr(0, 5).c_str() : "-");
        out["layers"].push_back({{"type", cat}, {"device_ms", t}, {"gflops", gf}});
    }
    // The layer types (its targets): every 3x3 convolution of the network, every linear layer, the attention.
    struct Group {
        const char* name;
        std::vector<std::string> cats;
        double target;
    };
    const std::vector<Group> groups{
        {"3x3 convolutions (encoder, decoder, reducer)", {"encoder_conv", "decoder_up", "reducer_conv"}, 55},
        {"linear layers (patch embedding, projections, MLP, reducer fc)",
         {"patch_embed", "attn_proj", "mlp", "reducer_fc"},
         45},
        {"fused attention", {"attention"}, 30}};
    std::printf("\nby the issue's layer types at batch %u:\n", timed_batch);
    std::printf("| type | device ms | GFLOP/s | target (at batch 8) |\n|---|---|---|---|\n");
    for (const Group& g : groups) {
        const auto [t, gf] = figures(g.cats);
        std::printf("| %s | %.2f | %.1f | >= %.0f |\n", g.name, t, gf, g.target);
        out["groups"].push_back({{"type", g.name}, {"device_ms", t}, {"gflops", gf}, {"target", g.target}});
    }
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
    return 0;
}
