#include "tools/train/weights_io.h"

#include <cstring>

#include "engine/model/params.h"

namespace sio_train {

torch::Tensor to_torch(const engine::reference::Tensor& t) {
    torch::Tensor out = torch::empty(t.shape, torch::kFloat);
    std::memcpy(out.data_ptr<float>(), t.ptr(), sizeof(float) * static_cast<size_t>(t.numel()));
    return out;
}

engine::reference::Tensor to_reference(const torch::Tensor& t) {
    const torch::Tensor c = t.detach().to(torch::kFloat).contiguous();
    engine::reference::Tensor out(engine::reference::Shape(c.sizes().begin(), c.sizes().end()));
    std::memcpy(out.ptr(), c.data_ptr<float>(), sizeof(float) * static_cast<size_t>(out.numel()));
    return out;
}

engine::model::Weights to_engine_weights(SioNetImpl& model) {
    engine::model::Weights w;
    w.config = model.config();
    const std::map<std::string, torch::Tensor> tensors = named_tensors(model);
    for (const engine::model::ParamSpec& p : engine::model::parameter_list(w.config)) {
        const auto it = tensors.find(p.name);
        if (it == tensors.end()) throw Error("sio-train: the model has no tensor \"" + p.name + "\"");
        w.tensors[p.name] = to_reference(it->second);
    }
    engine::model::check_weights(w, "exported model");
    return w;
}

void load_engine_weights(SioNetImpl& model, const engine::model::Weights& weights) {
    if (!(weights.config == model.config())) {
        throw Error("sio-train: weights of config \"" + weights.config.name + "\" do not fit model \"" +
                    model.config().name + "\"");
    }
    std::map<std::string, torch::Tensor> tensors = named_tensors(model);
    torch::NoGradGuard no_grad;
    for (const engine::model::ParamSpec& p : engine::model::parameter_list(weights.config)) {
        const auto it = tensors.find(p.name);
        if (it == tensors.end()) throw Error("sio-train: the model has no tensor \"" + p.name + "\"");
        const engine::reference::Tensor& src = weights.at(p.name);
        if (it->second.sizes() != torch::IntArrayRef(src.shape)) {
            throw Error("sio-train: tensor \"" + p.name + "\" has shape " + engine::reference::to_string(src.shape) +
                        " in the weights");
        }
        it->second.copy_(to_torch(src));
    }
}

SioNet model_from_weights(const engine::model::Weights& weights, ModelOptions options) {
    SioNet model(weights.config, options);
    load_engine_weights(*model, weights);
    model->eval();
    return model;
}

engine::reference::Tensor libtorch_forward(SioNetImpl& model, const engine::model::TileBatch& tiles, int64_t batch) {
    const SioNetConfig& c = model.config();
    const int64_t n = tiles.count, s = c.image_size, ch = c.in_channels, r = c.road_coefficients;
    if (n < 0 || static_cast<int64_t>(tiles.rgb_hwc.size()) != n * s * s * ch ||
        static_cast<int64_t>(tiles.road_coeffs.size()) != n * r) {
        throw Error("sio-train forward: " + std::to_string(n) + " tiles need " + std::to_string(n * s * s * ch) +
                    " image bytes and " + std::to_string(n * r) + " coefficients");
    }
    const bool was_training = model.is_training();
    model.eval();
    torch::NoGradGuard no_grad;
    engine::reference::Tensor out({n, c.out_channels(), s, s});
    const int64_t plane = c.out_channels() * s * s;
    for (int64_t first = 0; first < n; first += batch) {
        const int64_t count = std::min(batch, n - first);
        torch::Tensor rgb = torch::empty({count, s, s, ch}, torch::kUInt8);
        std::memcpy(rgb.data_ptr<uint8_t>(), tiles.rgb_hwc.data() + first * s * s * ch,
                    static_cast<size_t>(count * s * s * ch));
        torch::Tensor coeffs = torch::empty({count, r}, torch::kFloat);
        std::memcpy(coeffs.data_ptr<float>(), tiles.road_coeffs.data() + first * r,
                    sizeof(float) * static_cast<size_t>(count * r));
        const torch::Tensor probs = torch::sigmoid(model.forward(model.normalize(rgb), coeffs)).contiguous();
        std::memcpy(out.ptr() + first * plane, probs.data_ptr<float>(),
                    sizeof(float) * static_cast<size_t>(count * plane));
    }
    model.train(was_training);
    return out;
}

}  // namespace sio_train
