#include "tools/train/bench.h"

#include "tools/train/weights_io.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <torch/csrc/autograd/profiler_legacy.h>

namespace sio_train {
namespace {

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

BenchResult run_bench(const BenchOptions& o) {
    torch::manual_seed(1);
    SioNet model = o.weights.empty() ? SioNet(o.config, o.model)
                                     : model_from_weights(engine::model::load_weights(o.weights), o.model);
    const SioNetConfig c = model->config();
    torch::optim::AdamW optimizer(model->parameters(), torch::optim::AdamWOptions(1e-3));
    const torch::Tensor rgb =
        torch::randint(0, 256, {o.batch, c.image_size, c.image_size, c.in_channels}, torch::kUInt8);
    const torch::Tensor coeffs = torch::randn({o.batch, c.road_coefficients}) * 0.3;
    const torch::Tensor target = (torch::rand({o.batch, c.out_channels(), c.image_size, c.image_size}) < 0.01)
                                     .to(torch::kFloat)
                                     .contiguous(torch::MemoryFormat::ChannelsLast);
    std::vector<double> train_s, forward_s;
    model->train();
    for (int64_t i = 0; !o.forward_only && i < o.warmup + o.steps; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        optimizer.zero_grad();
        const torch::Tensor logits = model->forward(model->normalize(rgb), coeffs);
        const torch::Tensor loss = torch::binary_cross_entropy_with_logits(logits, target);
        loss.backward();
        optimizer.step();
        if (i >= o.warmup) train_s.push_back(seconds_since(t0));
    }
    if (!o.profile_path.empty() && !o.forward_only) {
        // One more step under the autograd profiler: a Chrome trace (chrome://tracing) of every op.
        torch::autograd::profiler::RecordProfile guard(o.profile_path);
        optimizer.zero_grad();
        const torch::Tensor loss =
            torch::binary_cross_entropy_with_logits(model->forward(model->normalize(rgb), coeffs), target);
        loss.backward();
        optimizer.step();
    }
    model->eval();
    {
        torch::NoGradGuard no_grad;
        for (int64_t i = 0; i < o.warmup + o.steps; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            const torch::Tensor probs = torch::sigmoid(model->forward(model->normalize(rgb), coeffs));
            if (i >= o.warmup) forward_s.push_back(seconds_since(t0));
        }
    }
    BenchResult r;
    r.train_ms_per_tile = 1e3 * median(train_s) / static_cast<double>(o.batch);
    r.forward_ms_per_tile = 1e3 * median(forward_s) / static_cast<double>(o.batch);
    return r;
}

}  // namespace sio_train
