#pragma once
// Point-wise activations, evaluated in double and rounded once to fp32.
#include <string>
#include <string_view>

#include "engine/reference/tensor.h"

namespace engine::reference {

enum class Activation {
    none,
    relu,
    leaky_relu,  // x > 0 ? x : slope * x
    gelu,        // exact: 0.5 x (1 + erf(x / sqrt 2)), torch.nn.GELU() default
    gelu_tanh,   // 0.5 x (1 + tanh(sqrt(2/pi) (x + 0.044715 x^3))), torch.nn.GELU(approximate="tanh");
                 // differs from the exact form by up to ~5e-4 near |x| ~ 2, so the two are not interchangeable
    silu,        // x * sigmoid(x)
    sigmoid,
};

// The activation and its one parameter (used by leaky_relu only).
struct ActivationSpec {
    Activation kind = Activation::none;
    float leaky_slope = 0.01f;  // torch.nn.LeakyReLU default
};

double activate(double x, const ActivationSpec& act);
void activate_inplace(Tensor& t, const ActivationSpec& act);

// "none", "relu", "leaky_relu", "gelu", "gelu_tanh", "silu", "sigmoid".
std::string activation_name(Activation a);
// Throws Error naming the text when it is not one of the names above.
Activation parse_activation(std::string_view name);

}  // namespace engine::reference
