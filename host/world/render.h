#pragma once
// The aerial renderer: a satellite-like RGB image of a Scene for any tile geometry (host/geo/tile.h), at any GSD.
// Labels come from hdmap::rasterize_lanes on the same TileGeometry, so image and label agree by construction.
// See docs/design/world.md "Renderer".
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "host/geo/tile.h"
#include "host/world/scene.h"

namespace host::world {

// The per-tile imaging conditions: what differs between two photographs of the same place.
struct TileVariation {
    Eigen::Vector3f gain_rgb{1, 1, 1};  // colour balance / exposure
    double gamma = 1.0;
    double haze = 0.0;           // added veiling light, 0..255
    double blur_sigma_px = 0.0;  // optics and resampling
    double noise_sigma = 0.0;    // sensor noise, 8-bit units
    int jpeg_quality = 0;        // 0: no compression
    // Misregistration: the image is rendered this many pixels off (tile axes), the label is not.
    Eigen::Vector2d shift_px = Eigen::Vector2d::Zero();
};

struct VariationRanges {
    double gain = 0.12, channel_gain = 0.05, gamma = 0.15, haze_max = 18.0;
    double blur_max_px = 1.0, noise_min = 1.0, noise_max = 5.0;
    int jpeg_min = 35, jpeg_max = 92;
    double jpeg_prob = 0.8;
    double shift_max_px = 3.0;  // a few pixels of misregistration between imagery and map
};

// A seeded random draw of the conditions.
TileVariation random_variation(std::uint64_t seed, const VariationRanges& ranges = {});

// Optional outputs for tests and pictures: coverage (0..255) of the layers, in the rendered (shifted) tile.
struct RenderLayers {
    cv::Mat road;        // asphalt
    cv::Mat lane_paint;  // lane-line paint (before wear)
    cv::Mat distractor_paint;
};

class AerialRenderer {
public:
    // Holds a reference to the scene (it must outlive the renderer); bakes the noise textures of texture_seed.
    AerialRenderer(const Scene& scene, std::uint64_t texture_seed);
    ~AerialRenderer();
    AerialRenderer(const AerialRenderer&) = delete;
    AerialRenderer& operator=(const AerialRenderer&) = delete;

    // Renders the tile into rgb (CV_8UC3, R, G, B; reallocated only when its size differs). Const, thread-safe.
    void render(const geo::TileGeometry& tile, const TileVariation& variation, cv::Mat& rgb,
                RenderLayers* layers = nullptr) const;
    cv::Mat render(const geo::TileGeometry& tile, const TileVariation& variation = {}) const;

    const Scene& scene() const { return scene_; }

private:
    struct Textures;
    const Scene& scene_;
    std::unique_ptr<const Textures> textures_;  // baked once
};

}  // namespace host::world
