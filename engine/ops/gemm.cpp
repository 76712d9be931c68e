#include "engine/ops/gemm.h"

#include "engine/ops/gemm_kernel.h"

namespace engine::ops {

Gemm::Gemm(vk::Context& ctx, const GemmOptions& o, Variant variant)
    : kernel_(std::make_shared<const detail::GemmKernel>(ctx, o, detail::MapOperand::None, variant)) {}

Gemm::Gemm(vk::Context& ctx, Activation act, bool bias, Variant variant)
    : Gemm(ctx, GemmOptions{act, bias, false, false, GemmOut::RowMajor}, variant) {}

void Gemm::record(vk::Recorder& rec, const vk::BufferSlice& a, const vk::BufferSlice& b, const vk::BufferSlice& bias,
                  const vk::BufferSlice& c, const GemmArgs& args, const char* label,
                  const vk::BufferSlice& residual) const {
    kernel_->record(rec, a, b, bias, c, args, {}, label, residual);
}

Variant Gemm::variant() const { return kernel_->variant(); }

}  // namespace engine::ops
