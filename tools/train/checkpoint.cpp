#include "tools/train/checkpoint.h"

#include <ATen/CPUGeneratorImpl.h>

#include <filesystem>

namespace sio_train {
namespace {

std::string read_string(torch::serialize::InputArchive& in, const std::string& key) {
    c10::IValue v;
    in.read(key, v);
    return v.toStringRef();
}

int64_t read_int(torch::serialize::InputArchive& in, const std::string& key) {
    c10::IValue v;
    in.read(key, v);
    return v.toInt();
}

torch::serialize::InputArchive open(const std::string& path) {
    torch::serialize::InputArchive in;
    try {
        in.load_from(path);
    } catch (const std::exception& e) {
        const std::string why = e.what();
        throw Error(path + ": not a readable sio-train checkpoint (" +
                    why.substr(0, std::min(why.find('\n'), size_t{120})) + ")");
    }
    return in;
}

bool stored_derived_head(torch::serialize::InputArchive& in) {
    c10::IValue v;
    return in.try_read("derived_head", v) && v.toInt() != 0;
}

void check_config(const std::string& path, torch::serialize::InputArchive& in, const SioNetImpl& model) {
    const SioNetConfig stored = engine::model::config_from_json(read_string(in, "config"), path);
    if (!(stored == model.config())) {
        throw Error(path + ": checkpoint of config \"" + stored.name + "\" does not match the model's config \"" +
                    model.config().name + "\"");
    }
    const bool head = stored_derived_head(in);
    if (head != model.options().derived_head) {
        throw Error(path + ": checkpoint " + (head ? "has" : "has no") + " derived_head, the model " +
                    (head ? "has none" : "has one") + " (train --derived-head)");
    }
}

}  // namespace

void save_checkpoint(const std::string& path, SioNetImpl& model, torch::optim::Optimizer& optimizer,
                     const TrainState& state) {
    torch::serialize::OutputArchive out, model_archive, optimizer_archive;
    out.write("config", c10::IValue(engine::model::to_json(model.config())));
    out.write("options", c10::IValue(state.options_json));
    out.write("epoch", c10::IValue(state.epoch));
    out.write("batch", c10::IValue(state.batch));
    out.write("step", c10::IValue(state.step));
    out.write("best_score", c10::IValue(state.best_score));
    out.write("derived_head", c10::IValue(static_cast<int64_t>(model.options().derived_head ? 1 : 0)));
    out.write("rng", at::detail::getDefaultCPUGenerator().get_state());
    model.save(model_archive);
    out.write("model", model_archive);
    optimizer.save(optimizer_archive);
    out.write("optimizer", optimizer_archive);
    const std::string tmp = path + ".tmp";
    out.save_to(tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw Error(path + ": cannot write the checkpoint (" + ec.message() + ")");
}

SioNetConfig checkpoint_config(const std::string& path) {
    torch::serialize::InputArchive in = open(path);
    return engine::model::config_from_json(read_string(in, "config"), path);
}

SioNet model_from_checkpoint(const std::string& path, ModelOptions options) {
    torch::serialize::InputArchive in = open(path);
    options.derived_head = stored_derived_head(in);
    SioNet model(engine::model::config_from_json(read_string(in, "config"), path), options);
    torch::serialize::InputArchive model_archive;
    in.read("model", model_archive);
    model->load(model_archive);
    model->eval();
    return model;
}

TrainState load_checkpoint(const std::string& path, SioNetImpl& model, torch::optim::Optimizer& optimizer) {
    torch::serialize::InputArchive in = open(path);
    check_config(path, in, model);
    TrainState s;
    s.options_json = read_string(in, "options");
    s.epoch = read_int(in, "epoch");
    s.batch = read_int(in, "batch");
    s.step = read_int(in, "step");
    c10::IValue best;
    in.read("best_score", best);
    s.best_score = best.toDouble();
    torch::Tensor rng;
    in.read("rng", rng);
    at::Generator generator = at::detail::getDefaultCPUGenerator();
    generator.set_state(rng);
    torch::serialize::InputArchive model_archive, optimizer_archive;
    in.read("model", model_archive);
    model.load(model_archive);
    in.read("optimizer", optimizer_archive);
    optimizer.load(optimizer_archive);
    return s;
}

void load_checkpoint_model(const std::string& path, SioNetImpl& model) {
    torch::serialize::InputArchive in = open(path);
    check_config(path, in, model);
    torch::serialize::InputArchive model_archive;
    in.read("model", model_archive);
    model.load(model_archive);
}

}  // namespace sio_train
