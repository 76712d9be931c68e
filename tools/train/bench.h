#pragma once
// `sio-train bench`: time training steps (forward + backward + AdamW) and eval forwards of a config on
// random tiles, to choose layer formulations and to size the preset (docs/design/training.md).
#include <cstdint>
#include <string>

#include "tools/train/model.h"

namespace sio_train {

struct BenchOptions {
    SioNetConfig config;
    ModelOptions model;
    int64_t batch = 16;
    int64_t warmup = 2;
    int64_t steps = 5;
    std::string profile_path;   // when set, one extra training step is traced to this Chrome trace file
    std::string weights;        // engine .safetensors: time these weights (their config wins over `config`)
    bool forward_only = false;  // skip the training steps (the peer comparison with the engine's inference)
};

struct BenchResult {
    double train_ms_per_tile = 0;    // median over steps
    double forward_ms_per_tile = 0;  // eval mode, no grad, median
};

BenchResult run_bench(const BenchOptions& options);

}  // namespace sio_train
