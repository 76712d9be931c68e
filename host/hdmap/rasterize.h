#pragma once
// Lane labels: a map's boundaries of the paper's three classes rasterized into the lane image of one tile,
// with exactly the tile geometry the tiling and the mapper use (host/geo/tile.h). See docs/design/hdmap.md
// "Lane labels".
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "host/geo/tile.h"
#include "host/hdmap/map.h"

namespace host::hdmap {

struct RasterOptions {
    // The paper draws 1 px lines at 0.25 m/px (8-connected). Wider: the pixels whose centres are closer than
    // width / 2 to the segment.
    int line_width_px = 1;
    bool anti_alias = false;  // off: values 0/1; on: coverage 0..255 (soft labels, cv::LINE_AA)
};

// A uniform grid over the segments of the boundaries that have a lane class, so that one tile touches only
// the segments near it. Built once per map; queries are const and thread-safe.
class SegmentIndex {
public:
    struct Segment {
        Eigen::Vector2d a_local, b_local;
        int boundary = 0;  // index into Map::boundaries
        LaneClass cls = LaneClass::kWhiteBroken;
    };

    explicit SegmentIndex(const Map& map, double cell_m = 32.0);

    // Indices (into segments()) of the segments whose bounding box meets the box [lo, hi], each once, sorted.
    std::vector<int> query(const Eigen::Vector2d& lo_local, const Eigen::Vector2d& hi_local) const;
    const std::vector<Segment>& segments() const { return segments_; }

private:
    std::vector<Segment> segments_;
    Eigen::Vector2d origin_local_ = Eigen::Vector2d::Zero();
    double cell_m_ = 32.0;
    int nx_ = 0, ny_ = 0;
    std::vector<int> cell_start_;  // CSR: items of cell c are cell_items_[cell_start_[c] .. cell_start_[c+1])
    std::vector<int> cell_items_;
};

// The tile's lane image: CV_8UC3, channel k = LaneClass k (0 white broken, 1 white solid, 2 yellow).
cv::Mat rasterize_lanes(const SegmentIndex& index, const geo::TileGeometry& tile, const RasterOptions& opt = {});
// Convenience for one-off tiles (builds an index each call).
cv::Mat rasterize_lanes(const Map& map, const geo::TileGeometry& tile, const RasterOptions& opt = {});

// The local-frame axis-aligned box that contains the tile grown by margin_px on every side.
void tile_bounds_local(const geo::TileGeometry& tile, double margin_px, Eigen::Vector2d& lo, Eigen::Vector2d& hi);

// Draws one segment (local metres) into a single-channel image of the tile (value: 1, or 255 with
// anti-aliasing); segments are clipped to the tile first. Exposed so tests can rasterize without the index.
void draw_segment(cv::Mat& channel, const geo::TileGeometry& tile, const Eigen::Vector2d& a_local,
                  const Eigen::Vector2d& b_local, const RasterOptions& opt);

}  // namespace host::hdmap
