#include "tools/train/commands.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "engine/model/weights.h"
#include "tools/train/bench.h"
#include "tools/train/checkpoint.h"
#include "tools/train/dataset.h"
#include "tools/train/loader.h"
#include "tools/train/show.h"
#include "tools/train/synthetic.h"
#include "tools/train/trainer.h"
#include "tools/train/weights_io.h"

namespace sio_train {
namespace {

// --preset NAME or --config FILE (the JSON of engine::model::to_json).
struct ConfigChoice {
    std::string preset = "lite", file;
    void add(CLI::App& sub) {
        sub.add_option("--preset", preset, "Network preset: lite or paper");
        sub.add_option("--config", file, "SIO-Net config JSON (overrides --preset)");
    }
    SioNetConfig get() const {
        if (file.empty()) return engine::model::preset(preset);
        std::ifstream in(file);
        if (!in) throw Error(file + ": cannot read");
        std::stringstream text;
        text << in.rdbuf();
        return engine::model::config_from_json(text.str(), file);
    }
};

struct ModelChoice {
    std::string attention = "grouped_conv", linear = "conv1x1";
    void add(CLI::App& sub) {
        sub.add_option("--attention", attention, "Attention formulation: grouped_conv or matmul");
        sub.add_option("--linear", linear, "Token Linear formulation: conv1x1 or matmul");
    }
    ModelOptions get() const {
        ModelOptions m;
        m.attention = parse_attention(attention);
        m.linear = parse_linear(linear);
        return m;
    }
};

void add_loss_options(CLI::App& sub, LossOptions& l, std::string& recon) {
    sub.add_option("--recon", recon, "Reconstruction loss: bce or focal");
    sub.add_option("--pos-weight", l.pos_weight, "bce: weight of lane pixels");
    sub.add_option("--focal-gamma", l.focal_gamma, "focal: gamma");
    sub.add_option("--focal-alpha", l.focal_alpha, "focal: weight of lane pixels (background 1 - alpha)");
    sub.add_option("--semantic-weight", l.semantic_weight, "Weight of the semantic (cluster count) loss; 0 disables");
    sub.add_option("--dice-weight", l.dice_weight, "Weight of a soft Dice term per class; 0 disables")
        ->check(CLI::NonNegativeNumber);
    sub.add_option("--connectivity", l.connectivity, "Cluster connectivity of the semantic loss: 4 or 8");
    sub.add_option("--label-dilate", l.label_dilate_px,
                   "Train on labels dilated by this many pixels (metrics use the 1 px labels)");
}

SioNet load_model(const std::string& weights, const std::string& checkpoint, const ModelOptions& m) {
    if (weights.empty() == checkpoint.empty()) throw Error("give exactly one of --weights and --checkpoint");
    if (!weights.empty()) return model_from_weights(engine::model::load_weights(weights), m);
    return model_from_checkpoint(checkpoint, m);
}

}  // namespace

void add_train_command(CLI::App& app, Commands& out) {
    auto o = std::make_shared<TrainOptions>();
    auto config = std::make_shared<ConfigChoice>();
    auto model = std::make_shared<ModelChoice>();
    auto recon = std::make_shared<std::string>("bce");
    auto no_augment = std::make_shared<bool>(false), no_resume = std::make_shared<bool>(false);
    CLI::App* sub = app.add_subcommand("train", "Train (or resume) SIO-Net on a dataset folder");
    sub->add_option("--data", o->data_dir, "Dataset root with <split>/<id>.{rgb.png,lanes.png,json}")->required();
    sub->add_option("--out", o->out_dir, "Run folder: last.ckpt, best.ckpt, metrics.jsonl")->required();
    sub->add_option("--train-split", o->train_split, "Training split folder");
    sub->add_option("--val-split", o->val_split, "Validation split folder");
    config->add(*sub);
    model->add(*sub);
    add_loss_options(*sub, o->loss, *recon);
    sub->add_option("--epochs", o->epochs, "Epochs");
    sub->add_option("--batch", o->batch_size, "Tiles per step");
    sub->add_option("--loader-threads", o->loader_threads, "Decoding / augmentation threads");
    sub->add_option("--lr", o->lr, "Peak learning rate (AdamW)");
    sub->add_option("--min-lr-ratio", o->min_lr_ratio, "Cosine decay floor, as a fraction of --lr");
    sub->add_option("--warmup", o->warmup_steps, "Linear warm-up steps");
    sub->add_option("--weight-decay", o->weight_decay, "AdamW weight decay (conv / linear weights)");
    sub->add_option("--grad-clip", o->grad_clip, "Global gradient norm clip; 0 disables");
    sub->add_option("--seed", o->seed, "Seed of initialisation, shuffling and augmentation");
    sub->add_option("--max-minutes", o->max_minutes, "Checkpoint and stop after this much wall time; 0: no limit");
    sub->add_option("--checkpoint-minutes", o->checkpoint_minutes, "Also checkpoint this often");
    sub->add_option("--max-steps", o->max_steps, "Checkpoint and stop after this many steps in total; 0: no limit");
    sub->add_option("--val-max-batches", o->val_max_batches, "Validate on at most this many batches; 0: all");
    sub->add_option("--tolerance-px", o->tolerance_px, "Tolerance band of the tolerant IoU");
    sub->add_option("--log-every", o->log_every, "Progress line every this many steps");
    sub->add_option("--scale-jitter", o->augment_options.scale_jitter, "Zoom factor range 1/(1+j)..1+j");
    sub->add_option("--blur-prob", o->augment_options.blur_prob, "Probability of a Gaussian blur");
    sub->add_flag("--no-augment", *no_augment, "Train without augmentation");
    sub->add_flag("--no-resume", *no_resume, "Start afresh even when <out>/last.ckpt exists");
    sub->add_option(
           "--init-weights", o->init_weights,
           "Engine .safetensors to start a fresh run from (fine-tuning; same config); a resumed run ignores it")
        ->check(CLI::ExistingFile);
    sub->add_flag(
        "--derived-head", o->model.derived_head,
        "A second output head for samples whose labels are derived (label_source), trainer-only; export picks one");
    out.emplace_back(sub, [=] {
        TrainOptions t = *o;
        t.config = config->get();
        t.model = model->get();
        t.model.derived_head = o->model.derived_head;
        t.loss.recon = parse_recon(*recon);
        t.augment = !*no_augment;
        t.resume = !*no_resume;
        const TrainResult r = train(t);
        return r.outcome == TrainOutcome::interrupted ? 130 : 0;
    });
}

void add_export_command(CLI::App& app, Commands& out) {
    auto checkpoint = std::make_shared<std::string>(), path = std::make_shared<std::string>();
    auto head = std::make_shared<std::string>("exact");
    CLI::App* sub = app.add_subcommand("export", "Write a checkpoint's model as engine safetensors weights");
    sub->add_option("--checkpoint", *checkpoint, "Checkpoint (last.ckpt / best.ckpt)")->required();
    sub->add_option("--out", *path, "Output .safetensors")->required();
    sub->add_option("--head", *head, "Output head of a --derived-head model: exact (the decoder's own) or derived")
        ->check(CLI::IsMember({"exact", "derived"}));
    out.emplace_back(sub, [=] {
        SioNet model = model_from_checkpoint(*checkpoint);
        if (*head == "derived" && !model->options().derived_head)
            throw Error(*checkpoint +
                        ": --head derived, but the checkpoint has no derived_head (train --derived-head)");
        if (*head == "derived") model->adopt_derived_head();
        engine::model::save_weights(*path, to_engine_weights(*model));
        std::printf("wrote %s (config \"%s\", head %s)\n", path->c_str(), model->config().name.c_str(), head->c_str());
        return 0;
    });
}

void add_average_command(CLI::App& app, Commands& out) {
    auto inputs = std::make_shared<std::vector<std::string>>();
    auto path = std::make_shared<std::string>();
    CLI::App* sub =
        app.add_subcommand("average", "Average engine .safetensors weights of one config (a model soup of fine-tunes)");
    sub->add_option("--weights", *inputs, "Two or more .safetensors files of the same config")
        ->required()
        ->delimiter(',');
    sub->add_option("--out", *path, "Output .safetensors")->required();
    out.emplace_back(sub, [=] {
        if (inputs->size() < 2) throw Error("average: give two or more --weights files");
        std::vector<engine::model::Weights> models;
        for (const std::string& p : *inputs) models.push_back(engine::model::load_weights(p));
        for (std::size_t i = 1; i < models.size(); ++i)
            if (!(models[i].config == models[0].config))
                throw Error((*inputs)[i] + ": another network config than " + inputs->front() +
                            " (average needs one config)");
        const engine::model::Weights mean = engine::model::average_weights(models);
        const std::string tmp = *path + ".tmp";
        engine::model::save_weights(tmp, mean);
        std::filesystem::rename(tmp, *path);
        std::printf("wrote %s: the mean of %zu models (config \"%s\")\n", path->c_str(), models.size(),
                    mean.config.name.c_str());
        return 0;
    });
}

void add_forward_command(CLI::App& app, Commands& out) {
    auto weights = std::make_shared<std::string>(), checkpoint = std::make_shared<std::string>();
    auto tiles = std::make_shared<std::string>(), path = std::make_shared<std::string>();
    auto model_choice = std::make_shared<ModelChoice>();
    auto batch = std::make_shared<int64_t>(8);
    CLI::App* sub = app.add_subcommand(
        "forward", "LibTorch forward (eval mode) on tiles: float32 probabilities [N, C, H, W] in id order");
    sub->add_option("--weights", *weights, "Engine .safetensors weights");
    sub->add_option("--checkpoint", *checkpoint, "Or a training checkpoint");
    sub->add_option("--tiles", *tiles, "Folder of <id>.rgb.png + <id>.json (labels not needed)")->required();
    sub->add_option("--out", *path, "Output: raw little-endian float32; <out>.json lists ids and shape")->required();
    sub->add_option("--batch", *batch, "Tiles per forward");
    model_choice->add(*sub);
    out.emplace_back(sub, [=] {
        SioNet model = load_model(*weights, *checkpoint, model_choice->get());
        const SioNetConfig& c = model->config();
        const Dataset data(*tiles, "", c.image_size, c.road_coefficients, false);
        LoaderOptions lo;
        lo.batch_size = *batch;
        lo.shuffle = false;
        lo.labels = false;
        BatchLoader loader(data, lo);
        std::ofstream bin(*path, std::ios::binary);
        nlohmann::json ids = nlohmann::json::array();
        torch::NoGradGuard no_grad;
        while (auto b = loader.next()) {
            const torch::Tensor probs =
                torch::sigmoid(model->forward(model->normalize(b->rgb), b->coeffs, b->derived)).contiguous();
            bin.write(reinterpret_cast<const char*>(probs.data_ptr<float>()),
                      static_cast<std::streamsize>(sizeof(float) * static_cast<size_t>(probs.numel())));
            for (const std::string& id : b->ids) ids.push_back(id);
        }
        if (!bin) throw Error(*path + ": cannot write");
        const nlohmann::json meta{{"ids", ids},
                                  {"shape", {data.size(), c.out_channels(), c.image_size, c.image_size}},
                                  {"dtype", "float32"},
                                  {"layout", "NCHW"},
                                  {"values", "sigmoid probabilities"}};
        std::ofstream(*path + ".json") << meta.dump(1) << "\n";
        std::printf("wrote %s: %lld tiles\n", path->c_str(), static_cast<long long>(data.size()));
        return 0;
    });
}

void add_eval_command(CLI::App& app, Commands& out) {
    auto weights = std::make_shared<std::string>(), checkpoint = std::make_shared<std::string>();
    auto data = std::make_shared<std::string>(), split = std::make_shared<std::string>("val");
    auto loss = std::make_shared<LossOptions>();
    auto recon = std::make_shared<std::string>("bce");
    auto batch = std::make_shared<int64_t>(16), tolerance = std::make_shared<int64_t>(2);
    auto threshold = std::make_shared<double>(0.5);
    CLI::App* sub = app.add_subcommand("eval", "Validation metrics of weights or a checkpoint on a split (JSON)");
    sub->add_option("--weights", *weights, "Engine .safetensors weights");
    sub->add_option("--checkpoint", *checkpoint, "Or a training checkpoint");
    sub->add_option("--data", *data, "Dataset root")->required();
    sub->add_option("--split", *split, "Split folder");
    sub->add_option("--batch", *batch, "Tiles per forward");
    sub->add_option("--tolerance-px", *tolerance, "Tolerance band of the tolerant IoU");
    sub->add_option("--threshold", *threshold, "Probability above which a pixel is predicted")
        ->check(CLI::Range(0.01, 0.99));
    add_loss_options(*sub, *loss, *recon);
    out.emplace_back(sub, [=] {
        SioNet model = load_model(*weights, *checkpoint, ModelOptions{});
        LossOptions l = *loss;
        l.recon = parse_recon(*recon);
        std::printf("%s\n", evaluate_json(*model, *data, *split, l, *batch, *tolerance, 0, *threshold).c_str());
        return 0;
    });
}

void add_show_command(CLI::App& app, Commands& out) {
    auto weights = std::make_shared<std::string>(), checkpoint = std::make_shared<std::string>();
    auto o = std::make_shared<ShowOptions>();
    CLI::App* sub = app.add_subcommand("show", "A picture of predictions next to labels: input | label | prediction");
    sub->add_option("--weights", *weights, "Engine .safetensors weights");
    sub->add_option("--checkpoint", *checkpoint, "Or a training checkpoint");
    sub->add_option("--data", o->data_dir, "Dataset root")->required();
    sub->add_option("--split", o->split, "Split folder");
    sub->add_option("--out", o->out_png, "Output PNG")->required();
    sub->add_option("--samples", o->samples, "Sample indices (sorted ids) to draw")->delimiter(',');
    sub->add_option("--count", o->count, "Without --samples: the first this many");
    sub->add_option("--threshold", o->threshold, "Probability threshold of the prediction");
    sub->add_option("--columns", o->columns, "Rows of panels per line");
    out.emplace_back(sub, [=] {
        SioNet model = load_model(*weights, *checkpoint, ModelOptions{});
        const int64_t n = show_predictions(*model, *o);
        std::printf("wrote %s: %lld samples\n", o->out_png.c_str(), static_cast<long long>(n));
        return 0;
    });
}

void add_synth_command(CLI::App& app, Commands& out) {
    auto dir = std::make_shared<std::string>();
    auto train_n = std::make_shared<int64_t>(64), val_n = std::make_shared<int64_t>(16),
         size = std::make_shared<int64_t>(256);
    auto seed = std::make_shared<uint64_t>(1);
    CLI::App* sub = app.add_subcommand("synth", "Write a small synthetic dataset (smoke tests)");
    sub->add_option("--out", *dir, "Dataset root")->required();
    sub->add_option("--train", *train_n, "Training samples");
    sub->add_option("--val", *val_n, "Validation samples");
    sub->add_option("--size", *size, "Tile size in pixels");
    sub->add_option("--seed", *seed, "Seed");
    out.emplace_back(sub, [=] {
        make_synthetic(*dir, "train", *train_n, *size, *seed);
        make_synthetic(*dir, "val", *val_n, *size, *seed + 1000003);
        std::printf("wrote %s/{train,val}\n", dir->c_str());
        return 0;
    });
}

void add_bench_command(CLI::App& app, Commands& out) {
    auto o = std::make_shared<BenchOptions>();
    auto config = std::make_shared<ConfigChoice>();
    auto model = std::make_shared<ModelChoice>();
    CLI::App* sub = app.add_subcommand("bench", "Time training steps and forwards on random tiles");
    config->add(*sub);
    model->add(*sub);
    sub->add_option("--batch", o->batch, "Tiles per step");
    sub->add_option("--steps", o->steps, "Timed steps (after --warmup)");
    sub->add_option("--warmup", o->warmup, "Untimed steps");
    sub->add_option("--profile", o->profile_path, "Write a Chrome trace of one more training step here");
    sub->add_option("--weights", o->weights, "Time these engine .safetensors weights (their config)");
    sub->add_flag("--forward-only", o->forward_only, "Time only eval forwards (inference)");
    out.emplace_back(sub, [=] {
        BenchOptions b = *o;
        b.config = config->get();
        if (!b.weights.empty()) b.config = engine::model::load_weights(b.weights).config;
        b.model = model->get();
        const BenchResult r = run_bench(b);
        std::printf(
            "config %s batch %lld threads %d attention %s linear %s: train %.2f ms/tile, forward %.2f ms/tile "
            "(%.2f tiles/s)\n",
            b.config.name.c_str(), static_cast<long long>(b.batch), at::get_num_threads(),
            attention_name(b.model.attention).c_str(), linear_name(b.model.linear).c_str(), r.train_ms_per_tile,
            r.forward_ms_per_tile, 1e3 / r.forward_ms_per_tile);
        return 0;
    });
}

}  // namespace sio_train
