// The training loop: it learns, it is deterministic for a seed, a stopped run resumes to the same weights
// as an uninterrupted one, and export writes engine weights that load and match the checkpoint.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>

#include "engine/model/weights.h"
#include "tools/train/checkpoint.h"
#include "tools/train/synthetic.h"
#include "tools/train/trainer.h"
#include "tools/train/weights_io.h"
#include "train_test_util.h"

namespace sio_train {
namespace {

TrainOptions tiny_run(const std::string& data, const std::string& out) {
    TrainOptions o;
    o.data_dir = data;
    o.out_dir = out;
    o.config = testing::tiny_config();
    o.epochs = 2;
    o.batch_size = 4;
    o.warmup_steps = 2;
    o.lr = 3e-3;
    o.loss.semantic_weight = 0.01;
    o.log_every = 0;
    o.checkpoint_minutes = 0;
    o.seed = 5;
    return o;
}

std::map<std::string, torch::Tensor> checkpoint_tensors(const std::string& path) {
    SioNet model(checkpoint_config(path));
    load_checkpoint_model(path, *model);
    return named_tensors(*model);
}

class TrainLoop : public ::testing::Test {
protected:
    void SetUp() override {
        make_synthetic(dir_.str() + "/data", "train", 12, 32, 1);
        make_synthetic(dir_.str() + "/data", "val", 4, 32, 2);
    }
    std::string data() const { return dir_.str() + "/data"; }
    std::string run(const std::string& name) const { return dir_.str() + "/" + name; }
    testing::TempDir dir_{"train_loop"};
};

TEST_F(TrainLoop, ResumedRunEqualsUninterruptedRun) {
    const TrainResult full = train(tiny_run(data(), run("full")));
    EXPECT_EQ(full.outcome, TrainOutcome::finished);
    EXPECT_EQ(full.step, 6);  // 2 epochs x 12 / 4

    TrainOptions part = tiny_run(data(), run("part"));
    part.max_steps = 4;  // stops inside epoch 2
    const TrainResult first = train(part);
    EXPECT_EQ(first.outcome, TrainOutcome::step_limit);
    EXPECT_EQ(first.step, 4);
    part.max_steps = 0;
    const TrainResult second = train(part);
    EXPECT_EQ(second.outcome, TrainOutcome::finished);
    EXPECT_EQ(second.step, 6);

    const auto a = checkpoint_tensors(run("full") + "/last.ckpt"), b = checkpoint_tensors(run("part") + "/last.ckpt");
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, t] : a) EXPECT_TRUE(torch::allclose(t, b.at(name), 1e-5, 1e-6)) << name;

    // One metrics line per epoch, with the paper's metrics.
    std::ifstream log(run("full") + "/metrics.jsonl");
    std::string line;
    int lines = 0;
    while (std::getline(log, line)) {
        ++lines;
        EXPECT_NE(line.find("\"pixel_accuracy\""), std::string::npos);
        EXPECT_NE(line.find("\"iou\""), std::string::npos);
    }
    EXPECT_EQ(lines, 2);
}

TEST_F(TrainLoop, LossDecreasesAndExportLoadsInTheEngine) {
    TrainOptions o = tiny_run(data(), run("learn"));
    o.epochs = 6;
    o.augment = false;
    train(o);
    std::ifstream log(run("learn") + "/metrics.jsonl");
    std::vector<double> losses;
    std::string line;
    while (std::getline(log, line)) {
        const size_t at = line.find("\"recon_loss\":");
        losses.push_back(std::stod(line.substr(at + 13)));
    }
    ASSERT_EQ(losses.size(), 6u);
    EXPECT_LT(losses.back(), 0.8 * losses.front());

    const std::string path = run("learn") + "/model.safetensors";
    SioNet model(checkpoint_config(run("learn") + "/last.ckpt"));
    load_checkpoint_model(run("learn") + "/last.ckpt", *model);
    engine::model::save_weights(path, to_engine_weights(*model));
    const engine::model::Weights w = engine::model::load_weights(path);
    EXPECT_EQ(w.config, o.config);
    const auto tensors = named_tensors(*model);
    for (const auto& [name, t] : w.tensors) EXPECT_TRUE(torch::equal(to_torch(t), tensors.at(name))) << name;
}

TEST_F(TrainLoop, DerivedHeadLearnsFromTheDerivedSamplesOnlyAndIsKeptInTheCheckpoint) {
    // Half the training samples marked derived: the head is trained by them; the model's own last layer too
    // (by the others). All exact: the derived head never gets a gradient and keeps its initial values.
    for (const bool mark : {true, false}) {
        const std::string d = dir_.str() + (mark ? "/marked" : "/unmarked");
        make_synthetic(d, "train", 12, 32, 1);
        make_synthetic(d, "val", 4, 32, 2);
        if (mark)
            for (int k = 0; k < 12; k += 2) {
                char id[32];
                std::snprintf(id, sizeof id, "/train/syn%05d.json", k);
                nlohmann::json j = nlohmann::json::parse(std::ifstream(d + id));
                j["label_source"] = "derived";
                std::ofstream(d + id) << j.dump();
            }
        TrainOptions o = tiny_run(d, run(mark ? "head-marked" : "head-unmarked"));
        o.model.derived_head = true;
        o.max_steps = 3;
        train(o);
        const std::string ckpt = o.out_dir + "/last.ckpt";
        SioNet trained = model_from_checkpoint(ckpt);
        ASSERT_TRUE(trained->options().derived_head);
        ModelOptions m;
        m.derived_head = true;
        torch::manual_seed(o.seed);
        SioNet initial(o.config, m);
        const auto a = named_tensors(*trained), b = named_tensors(*initial);
        EXPECT_EQ(torch::equal(a.at("derived_head.weight"), b.at("derived_head.weight")), !mark)
            << (mark ? "marked" : "unmarked");
        EXPECT_FALSE(torch::equal(a.at("decoder.1.up.weight"), b.at("decoder.1.up.weight")));
        // A model without the head cannot take this checkpoint (nor resume it).
        SioNet headless(checkpoint_config(ckpt));
        EXPECT_THROW(load_checkpoint_model(ckpt, *headless), Error);
        o.model.derived_head = false;
        o.max_steps = 4;
        EXPECT_THROW(train(o), Error);
    }
}

// A fresh run with init_weights starts from those weights: with lr 0 one step leaves every parameter as it was
// given (batch norm's running statistics do move), while the same run without them starts elsewhere; weights of
// another config are refused.
TEST_F(TrainLoop, InitWeightsStartAFreshRunFromEngineWeights) {
    TrainOptions a = tiny_run(data(), run("source"));
    a.max_steps = 3;
    train(a);
    SioNet trained(checkpoint_config(run("source") + "/last.ckpt"));
    load_checkpoint_model(run("source") + "/last.ckpt", *trained);
    const std::string weights = run("source") + "/model.safetensors";
    engine::model::save_weights(weights, to_engine_weights(*trained));

    auto params_after_one_step = [&](const std::string& name, const std::string& init) {
        TrainOptions o = tiny_run(data(), run(name));
        o.seed = 9;  // another random initialisation than the source run's
        o.lr = 0.0;
        o.max_steps = 1;
        o.init_weights = init;
        train(o);
        SioNet m(checkpoint_config(run(name) + "/last.ckpt"));
        load_checkpoint_model(run(name) + "/last.ckpt", *m);
        std::map<std::string, torch::Tensor> p;
        for (const auto& item : m->named_parameters()) p[item.key()] = item.value().detach().clone();
        return p;
    };
    const auto init = params_after_one_step("init", weights), fresh = params_after_one_step("fresh", "");
    int differ = 0;
    for (const auto& item : trained->named_parameters()) {
        EXPECT_TRUE(torch::equal(init.at(item.key()), item.value())) << item.key();
        differ += !torch::allclose(fresh.at(item.key()), item.value());
    }
    EXPECT_GT(differ, 10) << "without init_weights the run starts from its own random initialisation";

    TrainOptions other = tiny_run(data(), run("other"));
    other.config.mlp_hidden = 32;
    other.init_weights = weights;
    EXPECT_THROW(train(other), Error);
}

TEST_F(TrainLoop, RejectsACheckpointOfAnotherConfig) {
    TrainOptions o = tiny_run(data(), run("mismatch"));
    o.max_steps = 1;
    train(o);
    o.config.mlp_hidden = 32;
    EXPECT_THROW(train(o), Error);
}

}  // namespace
}  // namespace sio_train
