#include "tools/train/trainer.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "tools/train/checkpoint.h"
#include "tools/train/loader.h"
#include "tools/train/metrics.h"
#include "tools/train/weights_io.h"

namespace sio_train {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;
std::atomic<bool> g_stop{false};

extern "C" void on_signal(int sig) {
    g_stop.store(true);
    std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

// Installs the handlers for the lifetime of a training run.
class SignalScope {
public:
    SignalScope() {
        g_stop.store(false);
        old_int_ = std::signal(SIGINT, on_signal);
        old_term_ = std::signal(SIGTERM, on_signal);
    }
    ~SignalScope() {
        std::signal(SIGINT, old_int_);
        std::signal(SIGTERM, old_term_);
    }
    SignalScope(const SignalScope&) = delete;
    SignalScope& operator=(const SignalScope&) = delete;

private:
    void (*old_int_)(int);
    void (*old_term_)(int);
};

double minutes_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count() / 60.0; }

// Decay for conv / linear weights; none for biases, norms and embeddings (as in ViT / timm recipes).
std::vector<torch::optim::OptimizerParamGroup> param_groups(SioNetImpl& model, double weight_decay) {
    std::vector<torch::Tensor> decay, no_decay;
    for (const auto& item : model.named_parameters()) {
        const std::string& name = item.key();
        const bool embed = name.find("pos_embed") != std::string::npos || name.find("road_embed") != std::string::npos;
        (item.value().dim() >= 2 && !embed ? decay : no_decay).push_back(item.value());
    }
    std::vector<torch::optim::OptimizerParamGroup> groups;
    groups.emplace_back(
        decay, std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions().weight_decay(weight_decay)));
    groups.emplace_back(no_decay,
                        std::make_unique<torch::optim::AdamWOptions>(torch::optim::AdamWOptions().weight_decay(0.0)));
    return groups;
}

double learning_rate(const TrainOptions& o, int64_t step, int64_t total_steps) {
    if (step < o.warmup_steps) return o.lr * static_cast<double>(step + 1) / static_cast<double>(o.warmup_steps);
    const double t = total_steps > o.warmup_steps ? static_cast<double>(step - o.warmup_steps) /
                                                        static_cast<double>(total_steps - o.warmup_steps)
                                                  : 1.0;
    const double cosine = 0.5 * (1.0 + std::cos(std::numbers::pi * std::min(1.0, t)));
    return o.lr * (o.min_lr_ratio + (1.0 - o.min_lr_ratio) * cosine);
}

// Raw confusion counts (where the errors are: FP or FN), with the tolerant confusion where there is one.
nlohmann::json counts_json(const ClassCounts& k) {
    nlohmann::json j = {{"tp", k.tp},         {"fp", k.fp},         {"fn", k.fn},        {"tn", k.tn},
                        {"tol_tp", k.tol_tp}, {"tol_fp", k.tol_fp}, {"tol_fn", k.tol_fn}};
    if (!k.found_by.empty()) j["found_by"] = k.found_by;
    return j;
}

nlohmann::json metrics_json(const Metrics& m) {
    nlohmann::json acc = nlohmann::json::array(), iou = nlohmann::json::array(), tol = nlohmann::json::array();
    nlohmann::json counts = nlohmann::json::array();
    const ClassCounts& a = m.any_lane();
    nlohmann::json any_lane = counts_json(a);
    any_lane["tolerant_iou"] = m.any_lane_tolerant_iou();
    any_lane["tolerant_recall"] = 1.0 - static_cast<double>(a.tol_fn) / std::max<double>(1.0, a.tp + a.fn);
    any_lane["tolerant_precision"] = static_cast<double>(a.tol_tp) / std::max<double>(1.0, a.tp + a.fp);
    for (size_t c = 0; c < m.counts().size(); ++c) {
        acc.push_back(m.pixel_accuracy(static_cast<int64_t>(c)));
        iou.push_back(m.iou(static_cast<int64_t>(c)));
        tol.push_back(m.tolerant_iou(static_cast<int64_t>(c)));
        counts.push_back(counts_json(m.counts()[c]));
    }
    return {{"pixel_accuracy", acc},
            {"pixel_accuracy_mean", m.pixel_accuracy_mean()},
            {"iou", iou},
            {"miou", m.miou()},
            {"tolerant_iou", tol},
            {"tolerant_miou", m.tolerant_miou()},
            {"tolerance_px", m.tolerance_px()},
            {"threshold", m.threshold()},
            {"positive_fraction", m.positive_fraction()},
            {"ignored_fraction", m.ignored_fraction()},
            {"counts", counts},
            {"any_lane", any_lane}};
}

nlohmann::json evaluate(SioNetImpl& model, const Dataset& data, const LossOptions& loss, int64_t batch_size,
                        int64_t tolerance_px, int64_t max_batches, double threshold = 0.5) {
    const bool was_training = model.is_training();
    model.eval();
    torch::NoGradGuard no_grad;
    LoaderOptions lo;
    lo.batch_size = batch_size;
    lo.shuffle = false;
    BatchLoader loader(data, lo);
    Metrics metrics(model.config().out_channels(), tolerance_px, threshold);
    double recon = 0, semantic = 0;
    int64_t batches = 0, tiles = 0;
    while (auto b = loader.next()) {
        if (max_batches > 0 && batches >= max_batches) break;
        const torch::Tensor logits = model.forward(model.normalize(b->rgb), b->coeffs, b->derived);
        LossOptions with_semantic = loss;
        with_semantic.semantic_weight = 1.0;  // always report L_S, whatever its training weight
        const LossTerms t = compute_loss(logits, b->lanes, with_semantic, b->ignore);
        recon += t.recon.item<double>();
        semantic += t.semantic.item<double>();
        metrics.add(logits, b->lanes, b->ignore);
        ++batches;
        tiles += b->rgb.size(0);
    }
    model.train(was_training);
    nlohmann::json j = metrics_json(metrics);
    j["recon_loss"] = batches ? recon / static_cast<double>(batches) : 0.0;
    j["semantic_loss"] = batches ? semantic / static_cast<double>(batches) : 0.0;
    j["tiles"] = tiles;
    return j;
}

}  // namespace

std::string options_to_json(const TrainOptions& o) {
    return nlohmann::json{{"data_dir", o.data_dir},
                          {"train_split", o.train_split},
                          {"val_split", o.val_split},
                          {"attention", attention_name(o.model.attention)},
                          {"linear", linear_name(o.model.linear)},
                          {"derived_head", o.model.derived_head},
                          {"recon", recon_name(o.loss.recon)},
                          {"pos_weight", o.loss.pos_weight},
                          {"focal_gamma", o.loss.focal_gamma},
                          {"focal_alpha", o.loss.focal_alpha},
                          {"semantic_weight", o.loss.semantic_weight},
                          {"dice_weight", o.loss.dice_weight},
                          {"connectivity", o.loss.connectivity},
                          {"label_dilate_px", o.loss.label_dilate_px},
                          {"augment", o.augment},
                          {"epochs", o.epochs},
                          {"batch_size", o.batch_size},
                          {"lr", o.lr},
                          {"min_lr_ratio", o.min_lr_ratio},
                          {"warmup_steps", o.warmup_steps},
                          {"weight_decay", o.weight_decay},
                          {"grad_clip", o.grad_clip},
                          {"seed", o.seed},
                          {"init_weights", o.init_weights}}
        .dump();
}

std::string evaluate_json(SioNetImpl& model, const std::string& data_dir, const std::string& split,
                          const LossOptions& loss, int64_t batch_size, int64_t tolerance_px, int64_t max_batches,
                          double threshold) {
    const Dataset data(data_dir, split, model.config().image_size, model.config().road_coefficients);
    return evaluate(model, data, loss, batch_size, tolerance_px, max_batches, threshold).dump();
}

TrainResult train(const TrainOptions& o) {
    const Clock::time_point start = Clock::now();
    fs::create_directories(o.out_dir);
    const std::string last = (fs::path(o.out_dir) / "last.ckpt").string();
    const std::string best = (fs::path(o.out_dir) / "best.ckpt").string();
    const SioNetConfig& c = o.config;
    const Dataset train_data(o.data_dir, o.train_split, c.image_size, c.road_coefficients);
    const Dataset val_data(o.data_dir, o.val_split, c.image_size, c.road_coefficients);
    if (train_data.size() < o.batch_size) {
        throw Error(train_data.dir() + ": " + std::to_string(train_data.size()) + " samples, fewer than one batch of " +
                    std::to_string(o.batch_size));
    }
    torch::manual_seed(o.seed);
    SioNet model(c, o.model);
    torch::optim::AdamW optimizer(param_groups(*model, o.weight_decay), torch::optim::AdamWOptions(o.lr));
    TrainState state;
    state.options_json = options_to_json(o);
    if (o.resume && fs::exists(last)) {
        state = load_checkpoint(last, *model, optimizer);
        std::printf("resumed %s: epoch %lld, batch %lld, step %lld\n", last.c_str(),
                    static_cast<long long>(state.epoch + 1), static_cast<long long>(state.batch),
                    static_cast<long long>(state.step));
    } else if (!o.init_weights.empty()) {
        load_engine_weights(*model, engine::model::load_weights(o.init_weights));
        std::printf("initialised from %s\n", o.init_weights.c_str());
    }
    const int64_t steps_per_epoch = train_data.size() / o.batch_size;
    const int64_t total_steps = steps_per_epoch * o.epochs;
    SignalScope signals;
    TrainResult result;
    Clock::time_point last_save = Clock::now();
    const auto stop_reason = [&]() -> std::optional<TrainOutcome> {
        if (g_stop.load()) return TrainOutcome::interrupted;
        if (o.max_minutes > 0 && minutes_since(start) >= o.max_minutes) return TrainOutcome::budget_spent;
        if (o.max_steps > 0 && state.step >= o.max_steps) return TrainOutcome::step_limit;
        return std::nullopt;
    };
    model->train();
    for (; state.epoch < o.epochs; ++state.epoch, state.batch = 0) {
        LoaderOptions lo;
        lo.batch_size = o.batch_size;
        lo.threads = o.loader_threads;
        lo.augment = o.augment;
        lo.augment_options = o.augment_options;
        lo.drop_last = true;  // batch norm needs full batches
        lo.seed = o.seed;
        lo.epoch = state.epoch;
        lo.first_batch = state.batch;
        BatchLoader loader(train_data, lo);
        const Clock::time_point epoch_start = Clock::now();
        double loss_sum = 0, recon_sum = 0, semantic_sum = 0;
        int64_t batches = 0, tiles = 0;
        while (auto b = loader.next()) {
            if (const auto why = stop_reason()) {
                save_checkpoint(last, *model, optimizer, state);
                std::printf("%s: checkpoint %s (epoch %lld, batch %lld)\n",
                            *why == TrainOutcome::interrupted ? "interrupted" : "stopping", last.c_str(),
                            static_cast<long long>(state.epoch + 1), static_cast<long long>(state.batch));
                result.outcome = *why;
                result.epoch = state.epoch;
                result.step = state.step;
                return result;
            }
            const double lr = learning_rate(o, state.step, total_steps);
            for (auto& group : optimizer.param_groups())
                static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
            optimizer.zero_grad();
            const torch::Tensor logits = model->forward(model->normalize(b->rgb), b->coeffs, b->derived);
            const LossTerms t = compute_loss(logits, b->lanes, o.loss, b->ignore);
            t.total.backward();
            if (o.grad_clip > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), o.grad_clip);
            optimizer.step();
            ++state.step;
            state.batch = b->index + 1;
            loss_sum += t.total.item<double>();
            recon_sum += t.recon.item<double>();
            semantic_sum += t.semantic.item<double>();
            ++batches;
            tiles += b->rgb.size(0);
            if (o.log_every > 0 && state.step % o.log_every == 0) {
                const double s = std::chrono::duration<double>(Clock::now() - epoch_start).count();
                std::printf("epoch %lld step %lld loss %.5f (recon %.5f semantic %.4f) lr %.2e %.1f ms/tile\n",
                            static_cast<long long>(state.epoch + 1), static_cast<long long>(state.step),
                            loss_sum / static_cast<double>(batches), recon_sum / static_cast<double>(batches),
                            semantic_sum / static_cast<double>(batches), lr, 1e3 * s / static_cast<double>(tiles));
                std::fflush(stdout);
            }
            if (o.checkpoint_minutes > 0 && minutes_since(last_save) >= o.checkpoint_minutes) {
                save_checkpoint(last, *model, optimizer, state);
                last_save = Clock::now();
            }
        }
        const double train_s = std::chrono::duration<double>(Clock::now() - epoch_start).count();
        nlohmann::json val = evaluate(*model, val_data, o.loss, o.batch_size, o.tolerance_px, o.val_max_batches);
        const double score = val["tolerant_miou"].get<double>();
        nlohmann::json record{{"epoch", state.epoch + 1},
                              {"step", state.step},
                              {"lr", learning_rate(o, std::max<int64_t>(0, state.step - 1), total_steps)},
                              {"train",
                               {{"loss", batches ? loss_sum / static_cast<double>(batches) : 0.0},
                                {"recon_loss", batches ? recon_sum / static_cast<double>(batches) : 0.0},
                                {"semantic_loss", batches ? semantic_sum / static_cast<double>(batches) : 0.0},
                                {"batches", batches},
                                {"seconds", train_s},
                                {"ms_per_tile", tiles ? 1e3 * train_s / static_cast<double>(tiles) : 0.0}}},
                              {"val", val}};
        std::ofstream(fs::path(o.out_dir) / "metrics.jsonl", std::ios::app) << record.dump() << "\n";
        std::printf("epoch %lld done: val pixel accuracy %.5f, mIoU %.4f, tolerant mIoU %.4f\n",
                    static_cast<long long>(state.epoch + 1), val["pixel_accuracy_mean"].get<double>(),
                    val["miou"].get<double>(), score);
        std::fflush(stdout);
        result.last_val_tolerant_miou = score;
        const bool improved = score > state.best_score;
        if (improved) state.best_score = score;
        TrainState next = state;
        ++next.epoch;
        next.batch = 0;
        save_checkpoint(last, *model, optimizer, next);
        if (improved) save_checkpoint(best, *model, optimizer, next);
        last_save = Clock::now();
    }
    result.outcome = TrainOutcome::finished;
    result.epoch = state.epoch;
    result.step = state.step;
    return result;
}

}  // namespace sio_train
