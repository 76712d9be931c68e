#include "engine/model/weights.h"

#include <cmath>
#include <random>
#include <set>

#include "engine/model/safetensors.h"

namespace engine::model {
namespace {

using reference::Tensor;

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Normal samples from raw mt19937_64 output (std::normal_distribution differs between standard libraries).
class Sampler {
public:
    explicit Sampler(uint64_t seed) : rng_(seed) {}
    double uniform() { return (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)
    double normal() {
        const double u = uniform(), v = uniform();
        return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
    }
    double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

private:
    std::mt19937_64 rng_;
};

// Batch-norm parameters of a layer, or null when the layer's norm is not a batch norm.
struct BatchNormRefs {
    const Tensor *gamma, *beta, *mean, *var;
};

bool batch_norm_of(const Weights& w, const std::string& prefix, BatchNormRefs& out) {
    const auto it = w.tensors.find(prefix + ".norm.running_mean");
    if (it == w.tensors.end()) return false;
    out = {&w.at(prefix + ".norm.weight"), &w.at(prefix + ".norm.bias"), &it->second,
           &w.at(prefix + ".norm.running_var")};
    return true;
}

// Repeats each of the C values 4 times: the batch norm of the shuffled output applies to 4 conv channels.
Tensor repeat4(const Tensor& t) {
    Tensor out({4 * t.numel()});
    for (int64_t i = 0; i < out.numel(); ++i) out.data[i] = t.data[i / 4];
    return out;
}

}  // namespace

const Tensor& Weights::at(const std::string& name) const {
    const auto it = tensors.find(name);
    if (it == tensors.end()) throw Error("weights: no tensor \"" + name + "\"");
    return it->second;
}

void check_weights(const Weights& w, const std::string& where) {
    const std::vector<ParamSpec> specs = parameter_list(w.config);
    std::set<std::string> expected;
    for (const ParamSpec& p : specs) {
        expected.insert(p.name);
        const auto it = w.tensors.find(p.name);
        if (it == w.tensors.end()) {
            throw Error(where + ": tensor \"" + p.name + "\" is missing (config \"" + w.config.name + "\" needs " +
                        reference::to_string(p.shape) + ")");
        }
        if (it->second.shape != p.shape) {
            throw Error(where + ": tensor \"" + p.name + "\" has shape " + reference::to_string(it->second.shape) +
                        " but config \"" + w.config.name + "\" needs " + reference::to_string(p.shape));
        }
        if (it->second.numel() != reference::numel_of(p.shape)) {
            throw Error(where + ": tensor \"" + p.name + "\" holds " + std::to_string(it->second.numel()) + " values");
        }
        for (int64_t i = 0; i < it->second.numel(); ++i) {
            if (!std::isfinite(it->second.data[i])) {
                throw Error(where + ": tensor \"" + p.name + "\" has a non-finite value (" +
                            std::to_string(it->second.data[i]) + ") at flat index " + std::to_string(i));
            }
        }
        if (p.role == ParamRole::bn_running_var) {
            for (const float v : it->second.data) {
                if (v < 0.0f) throw Error(where + ": tensor \"" + p.name + "\" has a negative variance");
            }
        }
    }
    for (const auto& [name, t] : w.tensors) {
        if (!expected.count(name)) {
            throw Error(where + ": unexpected tensor \"" + name + "\" (not in config \"" + w.config.name + "\")");
        }
    }
}

Weights load_weights(const std::string& path) {
    SafetensorsContents file = read_safetensors(path);
    const auto meta = file.metadata.find(kConfigMetadataKey);
    if (meta == file.metadata.end()) {
        throw Error(path + ": no \"" + std::string(kConfigMetadataKey) +
                    "\" in __metadata__ (not an SIO-Net weights file)");
    }
    Weights w;
    w.config = config_from_json(meta->second, path);
    for (SafetensorsEntry& e : file.tensors) {
        if (ends_with(e.name, ".num_batches_tracked")) continue;  // a torch BatchNorm counter, unused at inference
        if (!e.is_float) {
            throw Error(path + ": tensor \"" + e.name + "\" has dtype " + e.dtype +
                        " (expected F32, F16, BF16 or F64)");
        }
        w.tensors.emplace(e.name, Tensor(e.shape, std::move(e.values)));
    }
    check_weights(w, path);
    return w;
}

void save_weights(const std::string& path, const Weights& w) {
    check_weights(w, path);
    std::vector<NamedTensor> list;
    for (const ParamSpec& p : parameter_list(w.config)) list.push_back({p.name, &w.at(p.name)});
    write_safetensors(path, {{kConfigMetadataKey, to_json(w.config)}, {"format", "sio-net"}}, list);
}

Weights average_weights(const std::vector<Weights>& models) {
    if (models.empty()) throw Error("average_weights: no models");
    Weights mean = models.front();
    for (std::size_t m = 1; m < models.size(); ++m) {
        if (!(models[m].config == mean.config))
            throw Error("average_weights: model " + std::to_string(m + 1) + " has another config than model 1");
        for (auto& [name, t] : mean.tensors) {
            const reference::Tensor& o = models[m].at(name);
            if (o.shape != t.shape) throw Error("average_weights: " + name + ": shapes differ between the models");
            for (int64_t i = 0; i < t.numel(); ++i)
                t.data[static_cast<std::size_t>(i)] += o.data[static_cast<std::size_t>(i)];
        }
    }
    // Summed in model order, then scaled once: the mean of identical models is bit-identical to them for 2^k models.
    const float inv = 1.0f / static_cast<float>(models.size());
    for (auto& [name, t] : mean.tensors)
        for (float& v : t.data) v *= inv;
    check_weights(mean, "average_weights");
    return mean;
}

Weights random_weights(const SioNetConfig& config, uint64_t seed) {
    Sampler s(seed);
    Weights w;
    w.config = config;
    for (const ParamSpec& p : parameter_list(config)) {
        Tensor t(p.shape);
        const double kaiming = std::sqrt(2.0 / static_cast<double>(p.fan_in));
        for (float& v : t.data) {
            double x = 0.0;
            switch (p.role) {
                case ParamRole::conv_weight:
                case ParamRole::up_weight:
                case ParamRole::linear_weight: x = kaiming * s.normal(); break;
                case ParamRole::conv_bias:
                case ParamRole::up_bias:
                case ParamRole::linear_bias: x = s.uniform(-0.05, 0.05); break;
                case ParamRole::norm_weight: x = s.uniform(0.8, 1.2); break;
                case ParamRole::norm_bias: x = s.uniform(-0.1, 0.1); break;
                case ParamRole::bn_running_mean: x = s.uniform(-0.1, 0.1); break;
                case ParamRole::bn_running_var: x = s.uniform(0.5, 1.5); break;
                case ParamRole::pos_embed: x = 0.02 * s.normal(); break;  // ViT's truncated-normal scale
                case ParamRole::road_embed_weight: x = s.normal(); break;
                case ParamRole::road_embed_bias: x = 0.02 * s.normal(); break;
            }
            v = static_cast<float>(x);
        }
        w.tensors.emplace(p.name, std::move(t));
    }
    return w;
}

reference::ConvWeights inference_conv(const Weights& w, const std::string& layer) {
    const SioNetConfig& c = w.config;
    const bool decoder = layer.rfind("decoder.", 0) == 0;
    const bool conv = layer.rfind("cnn_enc.", 0) == 0 || layer.rfind("reducer.convs.", 0) == 0;
    if (!decoder && !conv) throw Error("inference_conv: \"" + layer + "\" is not a conv layer");
    reference::ConvWeights out;
    if (conv) {
        out = {w.at(layer + ".conv.weight"), w.at(layer + ".conv.bias")};
    } else if (c.up_kind == UpKind::conv_pixel_shuffle) {
        out = {w.at(layer + ".up.weight"), w.at(layer + ".up.bias")};
    } else {
        out = reference::conv_transpose2x2_as_subpixel(w.at(layer + ".up.weight"), &w.at(layer + ".up.bias"), 1);
    }
    BatchNormRefs bn{};
    if (!batch_norm_of(w, layer, bn)) return out;
    const double eps = c.norm_eps;  // one epsilon for every conv-side norm
    if (!decoder) return reference::fold_batch_norm(out.weight, &out.bias, *bn.gamma, *bn.beta, *bn.mean, *bn.var, eps);
    return reference::fold_batch_norm(out.weight, &out.bias, repeat4(*bn.gamma), repeat4(*bn.beta), repeat4(*bn.mean),
                                      repeat4(*bn.var), eps);
}

}  // namespace engine::model
