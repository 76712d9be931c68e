#include "engine/ops/road_tokens.h"

#include "engine/ops/op_util.h"

namespace engine::ops {
namespace {
struct RoadPush {
    uint32_t d4, first, tokens, r;
    float scale[3];
};
}  // namespace

RoadTokens::RoadTokens(vk::Context& ctx, std::array<float, 3> scale)
    : scale_(scale),
      kernel_(&detail::compute_kernel(
          ctx, std::string(detail::variant("road_tokens")),
          {vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage, vk::Binding::Storage}, sizeof(RoadPush))) {
}

void RoadTokens::record(vk::Recorder& rec, const vk::BufferSlice& coeffs, const vk::BufferSlice& w,
                        const vk::BufferSlice& b, const vk::BufferSlice& h, uint32_t width, uint32_t first,
                        uint32_t tokens, uint32_t tiles) const {
    if (width % 4) throw vk::Error("RoadTokens: width must be a multiple of 4");
    detail::need_bytes(coeffs, uint64_t(tiles) * 3 * 4, "RoadTokens coefficients");
    detail::need_bytes(h, uint64_t(tiles) * tokens * width * 4, "RoadTokens tokens");
    const RoadPush p{width / 4, first, tokens, 3, {scale_[0], scale_[1], scale_[2]}};
    rec.dispatch(*kernel_, {coeffs, w, b, h}, p, {div_up(width / 4, detail::kLocal), 3, tiles}, "road_tokens");
}

}  // namespace engine::ops
