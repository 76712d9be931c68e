// ops::Eltwise: the binary ops and activations against plain formulas and reference::activate.
#include "engine/ops/eltwise.h"

#include "engine/reference/activation.h"
#include "op_harness.h"

using namespace engine;

TEST(Eltwise, OpsAndActivationsMatchReference) {
    vk::Context& ctx = sio_test::context();
    std::mt19937 rng(3);
    std::normal_distribution<float> d(0.0f, 3.0f);
    struct Op {
        const char* name;
        ops::EltwiseOp op;
        ops::Activation act;
        float alpha, beta;
    };
    for (uint32_t n : {1u, 255u, 256u, 257u, 4099u}) {
        std::vector<float> a(n), b(n);
        for (auto& v : a) v = d(rng);
        for (auto& v : b) v = d(rng);
        for (const Op& op : {Op{"add", ops::EltwiseOp::Add, ops::Activation::None, 0.5f, 2.0f},
                             Op{"mul relu", ops::EltwiseOp::Mul, ops::Activation::Relu, 1.0f, 1.0f},
                             Op{"gelu", ops::EltwiseOp::Unary, ops::Activation::Gelu, 1.0f, 1.0f},
                             Op{"sigmoid", ops::EltwiseOp::Unary, ops::Activation::Sigmoid, 1.0f, 1.0f}}) {
            sio_test::OpCase c{std::string(op.name) + ", n " + std::to_string(n),
                               {sio_test::floats(a), sio_test::floats(b)},
                               sio_test::zeros(n),
                               std::vector<float>(n),
                               1e-5};
            for (uint32_t i = 0; i < n; ++i) {
                switch (op.op) {
                    case ops::EltwiseOp::Add: c.expected[i] = op.alpha * a[i] + op.beta * b[i]; break;
                    case ops::EltwiseOp::Mul: c.expected[i] = std::max(0.0f, a[i] * b[i]); break;
                    default:
                        c.expected[i] = reference::activate(
                            a[i], {op.act == ops::Activation::Gelu ? reference::Activation::gelu
                                                                   : reference::Activation::sigmoid});
                }
                // GELU's erf (a rational approximation) is good to 5e-7; allow 2e-6 absolute per unit of input.
                if (op.act == ops::Activation::Gelu) c.bounds.push_back(2e-6 * (1 + std::abs(a[i])));
                if (op.act == ops::Activation::Sigmoid) c.bounds.push_back(1e-6);
            }
            const ops::Eltwise e(ctx, op.op, op.act);
            c.record = [&, n](vk::Recorder& rec, const sio_test::Slices& in, const vk::BufferSlice& out) {
                e.record(rec, in[0], in[1], out, n, op.alpha, op.beta);
            };
            EXPECT_TRUE(sio_test::run_case(c));
        }
    }
}
