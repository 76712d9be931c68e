#include "engine/ops/eltwise.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {
struct Push {
    uint32_t n4;
    float alpha, beta;
};
constexpr uint32_t kLocal = 256;
}  // namespace

Eltwise::Eltwise(vk::Context& ctx, EltwiseOp op, Activation act) : op_(op) {
    vk::KernelDesc d;
    d.shader = std::string(detail::variant("eltwise"));
    d.bindings = {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage};
    d.push_bytes = sizeof(Push);
    d.local_size = {kLocal, 1, 1};
    d.spec = {static_cast<uint32_t>(op), static_cast<uint32_t>(act)};
    kernel_ = &ctx.kernels().get(d);
}

void Eltwise::record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& y,
                     uint32_t n, float alpha, float beta, const char* label) const {
    const uint32_t n4 = pad4(n) / 4;
    if (n4 == 0) return;
    const uint64_t bytes = uint64_t(n4) * 16;
    if (a.size < bytes || y.size < bytes || (op_ != EltwiseOp::Unary && b.size < bytes))
        throw vk::Error("Eltwise: a buffer holds fewer than " + std::to_string(n) + " elements");
    const Push p{n4, alpha, beta};
    rec.dispatch(*kernel_, {a, op_ == EltwiseOp::Unary ? a : b, y}, p, {div_up(n4, kLocal), 1, 1}, label);
}

}  // namespace engine::ops
