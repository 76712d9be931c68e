#include "engine/ops/input_prep.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {
struct InputPush {
    uint32_t hw, tiles;
    float mean[3], inv_std[3];
};
}  // namespace

InputPrep::InputPrep(vk::Context& ctx, std::array<float, 3> mean, std::array<float, 3> std)
    : mean_(mean),
      kernel_(&detail::compute_kernel(ctx, std::string(detail::variant("input_prep")),
                                      {vk::Binding::Storage, vk::Binding::Storage}, sizeof(InputPush))) {
    for (int c = 0; c < 3; ++c) inv_std_[c] = 1.0f / std[c];
}

void InputPrep::record(vk::Recorder& rec, const vk::BufferSlice& bytes, const vk::BufferSlice& x, uint32_t pixels,
                       uint32_t tiles) const {
    detail::need_bytes(bytes, uint64_t(tiles) * pixels * 3, "InputPrep input");
    detail::need_bytes(x, uint64_t(tiles) * pixels * 3 * 4, "InputPrep output");
    const InputPush p{pixels, tiles, {mean_[0], mean_[1], mean_[2]}, {inv_std_[0], inv_std_[1], inv_std_[2]}};
    rec.dispatch(*kernel_, {bytes, x}, p, {div_up(div_up(pixels, 4), detail::kLocal), tiles, 1}, "input_prep");
}

}  // namespace engine::ops
