#pragma once
// Lane image -> lane points in the region's local metric frame (x east, y north, metres).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "host/geo/tile.h"

namespace host::mapper {

// The network's classes, in channel order.
enum LaneClass : int8_t { kWhiteBroken = 0, kWhiteSolid = 1, kYellow = 2 };
inline constexpr int kLaneClasses = 3;

// One network output (or ground-truth lane image): per-class probabilities, CHW, channel c at
// prob[c * width * height + row * width + col]. geometry says where its pixels lie; width and height must match it.
struct LaneImage {
    int width = 0;
    int height = 0;
    std::vector<float> prob;
    host::geo::TileGeometry geometry;
    int64_t road_id = 0;
};

struct LanePoint {
    Eigen::Vector2d p_local;
    float prob = 0.0f;  // probability of lane_class at this pixel
    int8_t lane_class = 0;
    int32_t image = 0;  // index of the lane image it came from
};

// One point per pixel whose most probable class reaches threshold, at the pixel centre (TileGeometry::
// pixel_centre_to_local: the paper's image-to-point equation with its typo resolved). Appends to out.
// Throws host::mapper::Error when the image's size or buffer does not match its geometry.
void append_lane_points(const LaneImage& image, int32_t image_index, float threshold, std::vector<LanePoint>& out);

}  // namespace host::mapper
