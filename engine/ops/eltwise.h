#pragma once
// Elementwise ops on whole vec4s: y = act(alpha * a), y = act(alpha * a + beta * b), y = act(alpha * a * beta * b).
#include "engine/ops/variant.h"
#include "engine/vk/recorder.h"

namespace engine::ops {

enum class EltwiseOp : uint32_t { Unary = 0, Add = 1, Mul = 2 };

class Eltwise {
public:
    Eltwise(vk::Context& ctx, EltwiseOp op, Activation act = Activation::None);
    // n: element count (rounded up to whole vec4s; buffers hold at least pad4(n) floats). y may alias a or b.
    void record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& y,
                uint32_t n, float alpha = 1.0f, float beta = 1.0f, const char* label = "eltwise") const;

private:
    EltwiseOp op_;
    const vk::Kernel* kernel_;
};

}  // namespace engine::ops
