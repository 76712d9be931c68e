#pragma once
// Internal to host/world: what the scene builders share.
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "host/hdmap/rasterize.h"
#include "host/world/scene.h"

namespace host::world::detail {

// One lane prepared for placing things on it.
struct LaneInfo {
    Polyline centre, left, right;  // all oriented along the lane
    std::vector<double> s;         // arc length along centre
    double length_m = 0.0;
    bool intersection = false;
    std::string kind;  // hdmap::Lane::kind
    bool ends_at_junction = false, starts_at_junction = false;
    double width_m(double s_m) const;  // distance between the side chains at s_m (3.5 m where unknown)
};
std::vector<LaneInfo> lane_infos(const hdmap::Map& map);

// FNV-1a: a platform-independent hash of a string (std::hash is not specified).
std::uint64_t fnv1a(const std::string& text);

// The distance from every point of the region to the road surface, on a coarse grid (for placing objects).
class RoadDistance {
public:
    RoadDistance(const Scene& scene, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
    double at(const Eigen::Vector2d& p) const;                 // metres (0 on the road; large outside the grid)
    Eigen::Vector2d gradient(const Eigen::Vector2d& p) const;  // unit vector away from the nearest road
    // Occupancy of placed buildings (so that they do not overlap), same grid.
    bool free(const Polygon& poly) const;
    void occupy(const Polygon& poly);

private:
    cv::Point2f cell(const Eigen::Vector2d& p) const;
    Eigen::Vector2d lo_;
    double res_m_ = 1.0;
    cv::Mat dist_;  // CV_32F, metres
    cv::Mat used_;  // CV_8U
};

// True when the polygon keeps at least clearance_m from every labelled boundary segment of the index.
bool clear_of_labels(const hdmap::SegmentIndex& labels, const Polygon& poly, double clearance_m);

// A rectangle centred at c, with half-length hl along unit d and half-width hw across it, counter-clockwise.
Polygon oriented_rect(const Eigen::Vector2d& c, const Eigen::Vector2d& d, double hl, double hw);

void place_distractors(const std::vector<LaneInfo>& lanes, const hdmap::SegmentIndex& labels, const SceneConfig& cfg,
                       Scene& scene);
void place_vehicles(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& scene);
void place_surface_wear(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& scene);
void place_surroundings(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& scene);

}  // namespace host::world::detail
