#include "commands.h"
#include "tools/pipeline/device_options.h"

#include "tools/pipeline/files.h"
#include "engine/model/params.h"
#include "engine/ops/variant.h"
#include "engine/session/session.h"
#include "engine/vk/context.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>

namespace sio_cli {
namespace {

struct BenchArgs {
    std::string preset = "lite", weights, json_out;
    std::vector<uint32_t> batches{1, 4, 8};
    int reps = 3;
    std::string kernels = "auto";
    bool fp16_weights = false;
};

int run_bench(const BenchArgs& a, const Global& g) {
    const engine::vk::ContextOptions o = context_options(g.device, g.validation);
    engine::model::Weights w;
    try {
        w = a.weights.empty() ? engine::model::random_weights(engine::model::preset(a.preset), 1)
                              : engine::model::load_weights(a.weights);
    } catch (const std::exception& e) { throw InputError(e.what()); }
    engine::vk::Context ctx(o);
    const engine::ops::Variant variant =
        engine::ops::parse_variant(a.kernels).value_or(engine::ops::Variant::Auto);  // checked by CLI11
    if (a.fp16_weights && engine::ops::resolve(variant, ctx.info()) == engine::ops::Variant::Cpu)
        throw InputError("--fp16-weights needs the gpu kernel family, and device '" + ctx.info().name +
                         "' runs the cpu one (add --kernels gpu to run it there anyway)");
    const double gflop = engine::model::total(engine::model::count_flops(w.config)) * 1e-9;
    std::printf("device %s, network %s (%.3f GFLOP per tile), %s kernels%s\n", ctx.info().name.c_str(),
                w.config.name.c_str(), gflop, a.kernels.c_str(), a.fp16_weights ? ", fp16 weights" : "");
    std::printf("| batch | ms per batch | tiles/s | GFLOP/s | device MiB per tile |\n|---|---|---|---|---|\n");
    nlohmann::json out = {{"device", ctx.info().name}, {"network", w.config.name}, {"gflop_per_tile", gflop}};
    const int64_t s = w.config.image_size;
    const uint32_t max_b = *std::max_element(a.batches.begin(), a.batches.end());
    std::vector<uint8_t> rgb(size_t(max_b) * s * s * 3);
    std::mt19937 rng(1);
    for (auto& b : rgb) b = static_cast<uint8_t>(rng());
    std::vector<float> coeffs(size_t(max_b) * 3, 0.1f);
    for (uint32_t b : a.batches) {
        engine::session::SessionOptions so;
        so.max_batch = b;
        so.variant = variant;
        so.half_weights = a.fp16_weights;
        engine::session::Session session(ctx, w, so);
        const engine::model::TileBatch tiles{b, std::span<const uint8_t>(rgb.data(), size_t(b) * s * s * 3),
                                             std::span<const float>(coeffs.data(), size_t(b) * 3)};
        std::vector<float> probs(session.output_floats(b));
        session.run(tiles, probs);  // warm-up (records the command buffer)
        std::vector<double> ms;
        for (int r = 0; r < a.reps; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            session.run(tiles, probs);
            ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(ms.begin(), ms.end());
        const double m = ms[ms.size() / 2], tps = b * 1e3 / m;
        const double mib = double(session.activation_bytes()) / b / (1 << 20);
        std::printf("| %u | %.1f | %.2f | %.1f | %.1f |\n", b, m, tps, gflop * tps, mib);
        out["batches"].push_back({{"batch", b},
                                  {"ms", m},
                                  {"tiles_per_s", tps},
                                  {"gflops", gflop * tps},
                                  {"device_mib_per_tile", mib},
                                  {"weights_mib", double(session.weight_bytes()) / (1 << 20)}});
    }
    if (!a.json_out.empty()) write_file_atomic(a.json_out, out.dump(2) + "\n");
    return kOk;
}

}  // namespace

Runner add_bench(CLI::App& app, const Global& global) {
    auto a = std::make_shared<BenchArgs>();
    app.add_option("--preset", a->preset, "Network preset with random weights (lite or paper)");
    app.add_option("--weights", a->weights, "Time these weights instead of a preset");
    app.add_option("--batches", a->batches, "Batch sizes")->delimiter(',');
    app.add_option("--reps", a->reps, "Timed runs per batch size (the median is reported)")->check(CLI::Range(1, 100));
    app.add_option("--json", a->json_out, "Also write the figures as JSON here");
    app.add_option("--kernels", a->kernels,
                   "Kernel family: auto (by device class), cpu (lavapipe-tuned) or gpu (shared-memory tiles)")
        ->check(CLI::IsMember({"auto", "cpu", "gpu"}));
    app.add_flag("--fp16-weights", a->fp16_weights, "Store the weights as fp16 (the gpu kernel family only)");
    return [a, &global] { return run_bench(*a, global); };
}

}  // namespace sio_cli
