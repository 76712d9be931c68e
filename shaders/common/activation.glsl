// Activations shared by every kernel that fuses one. Codes match engine::ops::Activation.
#ifndef SIO_ACTIVATION_GLSL
#define SIO_ACTIVATION_GLSL

#define ACT_NONE 0
#define ACT_RELU 1
#define ACT_GELU 2
#define ACT_SIGMOID 3
#define ACT_SILU 4

// erf by Abramowitz & Stegun 7.1.26 (|error| < 1.5e-7), enough for fp32 GELU: GLSL has no erf.
float sio_erf(float x) {
    float s = sign(x);
    float a = abs(x);
    float t = 1.0 / (1.0 + 0.3275911 * a);
    float y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t - 0.284496736) * t + 0.254829592) * t * exp(-a * a);
    return s * y;
}
vec4 sio_erf4(vec4 x) { return vec4(sio_erf(x.x), sio_erf(x.y), sio_erf(x.z), sio_erf(x.w)); }

// Exact (erf) GELU, as torch.nn.GELU() by default.
vec4 sio_gelu(vec4 x) { return 0.5 * x * (1.0 + sio_erf4(x * 0.70710678118654752)); }
// exp(-x) overflows to inf for x < -88; 1/(1+inf) = 0 is the right limit, so no clamp is needed.
vec4 sio_sigmoid(vec4 x) { return 1.0 / (1.0 + exp(-x)); }

vec4 sio_activate(vec4 x, uint act) {
    if (act == ACT_RELU) return max(x, vec4(0.0));
    if (act == ACT_GELU) return sio_gelu(x);
    if (act == ACT_SIGMOID) return sio_sigmoid(x);
    if (act == ACT_SILU) return x * sio_sigmoid(x);
    return x;
}
#endif
