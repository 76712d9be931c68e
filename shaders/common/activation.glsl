// Activations shared by every kernel that fuses one. Codes match engine::ops::Activation.
#ifndef SIO_ACTIVATION_GLSL
#define SIO_ACTIVATION_GLSL

#define ACT_NONE 0
#define ACT_RELU 1
#define ACT_GELU 2
#define ACT_SIGMOID 3
#define ACT_SILU 4

// erf as a rational function of x on [-4, 4] (outside it erf is +-1 in fp32): x P(x^2) / Q(x^2), the
// coefficients of Eigen's generic_fast_erf_float, |error| < 5e-7 in fp32: 11 FMAs and one divide, cheaper than the
// exp-based forms (GLSL has no erf). Q < 0 on the whole range, so 1 / Q = -inversesqrt(Q^2), at least as fast as a
// plain divide on llvmpipe (docs/design/engine-network.md).
vec4 sio_erf4(vec4 xin) {
    const vec4 x = clamp(xin, vec4(-4.0), vec4(4.0)), x2 = x * x;
    vec4 p = fma(x2, vec4(-2.72614225801306e-10), vec4(2.77068142495902e-08));
    p = fma(x2, p, vec4(-2.10102402082508e-06));
    p = fma(x2, p, vec4(-5.69250639462346e-05));
    p = fma(x2, p, vec4(-7.34990630326855e-04));
    p = fma(x2, p, vec4(-2.95459980854025e-03));
    p = fma(x2, p, vec4(-1.60960333262415e-02));
    vec4 q = fma(x2, vec4(-1.45660718464996e-05), vec4(-2.13374055278905e-04));
    q = fma(x2, q, vec4(-1.68282697438203e-03));
    q = fma(x2, q, vec4(-7.37332916720468e-03));
    q = fma(x2, q, vec4(-1.42647390514189e-02));
    return -x * p * inversesqrt(q * q);
}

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
