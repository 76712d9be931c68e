#pragma once
// Where lane images come from: SIO-Net on the Vulkan device, or the ground-truth map rasterized (an oracle:
// the paper's experiment that judges the mapper alone).
#include "host/geo/tile.h"
#include "host/hdmap/rasterize.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace engine::vk {
class Context;
}
namespace engine::session {
class Session;
}

namespace pipeline {

// One network input: a masked uint8 RGB tile (HWC, 256 x 256) and its road-shape coefficients.
struct TileInput {
    host::geo::TileGeometry geometry;
    std::vector<uint8_t> rgb;
    std::array<float, 3> coeffs{};
};

class LaneSource {
public:
    virtual ~LaneSource() = default;
    // Appends 3 x H x W uint8 probabilities (0..255) per tile, in order.
    virtual void infer(const std::vector<TileInput>& tiles, std::vector<uint8_t>& out) = 0;
    virtual std::string describe() const = 0;
    virtual uint32_t max_batch() const = 0;
};

// The shipped model (models/sio-lite.safetensors of the source tree this binary was built from; SIO_WEIGHTS
// in the environment overrides it), or "" when there is none.
std::string shipped_weights();

// fp16_weights: the weights stored as fp16 (GPU devices; on a CPU device an InputError).
std::unique_ptr<LaneSource> make_network_source(const std::string& weights, uint32_t batch, const std::string& device,
                                                bool validation, bool fp16_weights = false);
std::unique_ptr<LaneSource> make_oracle_source(const host::hdmap::Map& ground_truth);

}  // namespace pipeline
