#pragma once
// The training loop: AdamW with warm-up + cosine decay, per-epoch validation into a JSON-lines metrics log,
// checkpoints (every epoch, every checkpoint_minutes, on SIGINT/SIGTERM and when max_minutes is spent),
// resume from <out_dir>/last.ckpt, deterministic for a seed (docs/design/training.md).
#include <cstdint>
#include <string>

#include "tools/train/augment.h"
#include "tools/train/loss.h"
#include "tools/train/model.h"

namespace sio_train {

struct TrainOptions {
    std::string data_dir;  // <data_dir>/<train_split>, <data_dir>/<val_split>
    std::string out_dir;   // last.ckpt, best.ckpt, metrics.jsonl
    std::string train_split = "train";
    std::string val_split = "val";
    SioNetConfig config;
    ModelOptions model;
    LossOptions loss;
    bool augment = true;
    AugmentOptions augment_options;
    int64_t epochs = 10;
    int64_t batch_size = 16;
    int64_t loader_threads = 1;
    double lr = 2e-3;
    double min_lr_ratio = 0.05;  // cosine decays to lr * this
    int64_t warmup_steps = 200;
    double weight_decay = 0.05;  // AdamW, on conv / linear weights only
    double grad_clip = 1.0;      // global L2 norm; 0 disables
    uint64_t seed = 1;
    double max_minutes = 0;          // stop (after a checkpoint) once this much wall time is spent; 0: no limit
    double checkpoint_minutes = 10;  // also checkpoint this often inside an epoch
    int64_t max_steps = 0;           // stop after this many optimizer steps in total; 0: no limit (tests)
    int64_t val_max_batches = 0;     // 0: the whole validation split
    int64_t tolerance_px = 2;        // tolerant IoU band
    int64_t log_every = 20;          // progress line every this many steps
    bool resume = true;              // continue from <out_dir>/last.ckpt when it exists
    // Engine .safetensors weights a fresh run starts from instead of a random initialisation (fine-tuning: a new
    // optimizer and schedule); their config must be the run's. A resumed run keeps its checkpoint's weights.
    std::string init_weights;
};

enum class TrainOutcome { finished, budget_spent, step_limit, interrupted };

struct TrainResult {
    TrainOutcome outcome = TrainOutcome::finished;
    int64_t epoch = 0, step = 0;  // position reached
    double last_val_tolerant_miou = -1;
};

std::string options_to_json(const TrainOptions& o);

// Runs (or resumes) a training. SIGINT/SIGTERM during the run save a checkpoint and return `interrupted`.
TrainResult train(const TrainOptions& options);

// Evaluates a model on a split (no augmentation): one metrics record as a JSON object text.
std::string evaluate_json(SioNetImpl& model, const std::string& data_dir, const std::string& split,
                          const LossOptions& loss, int64_t batch_size, int64_t tolerance_px, int64_t max_batches,
                          double threshold = 0.5);

}  // namespace sio_train
