#include "engine/reference/activation.h"

#include <array>
#include <cmath>
#include <utility>

namespace engine::reference {
namespace {

constexpr std::array<std::pair<Activation, std::string_view>, 7> kNames{{
    {Activation::none, "none"},
    {Activation::relu, "relu"},
    {Activation::leaky_relu, "leaky_relu"},
    {Activation::gelu, "gelu"},
    {Activation::gelu_tanh, "gelu_tanh"},
    {Activation::silu, "silu"},
    {Activation::sigmoid, "sigmoid"},
}};

double sigmoid(double x) {
    // Two branches so that exp never overflows for large |x|.
    if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
    const double e = std::exp(x);
    return e / (1.0 + e);
}

}  // namespace

double activate(double x, const ActivationSpec& act) {
    switch (act.kind) {
        case Activation::none: return x;
        case Activation::relu: return x > 0.0 ? x : 0.0;
        case Activation::leaky_relu: return x > 0.0 ? x : static_cast<double>(act.leaky_slope) * x;
        case Activation::gelu: return 0.5 * x * (1.0 + std::erf(x / std::sqrt(2.0)));
        case Activation::gelu_tanh: {
            const double k = std::sqrt(2.0 / 3.14159265358979323846);
            return 0.5 * x * (1.0 + std::tanh(k * (x + 0.044715 * x * x * x)));
        }
        case Activation::silu: return x * sigmoid(x);
        case Activation::sigmoid: return sigmoid(x);
    }
    return x;
}

void activate_inplace(Tensor& t, const ActivationSpec& act) {
    if (act.kind == Activation::none) return;
    for (float& v : t.data) v = static_cast<float>(activate(v, act));
}

std::string activation_name(Activation a) {
    for (const auto& [kind, name] : kNames) {
        if (kind == a) return std::string(name);
    }
    return "?";
}

Activation parse_activation(std::string_view name) {
    for (const auto& [kind, n] : kNames) {
        if (n == name) return kind;
    }
    throw Error("unknown activation \"" + std::string(name) +
                "\" (expected none, relu, leaky_relu, gelu, gelu_tanh, silu or sigmoid)");
}

}  // namespace engine::reference
