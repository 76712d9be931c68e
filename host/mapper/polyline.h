#pragma once
// Point set of one lane -> ordered, smoothed, simplified polyline; and small polyline geometry helpers.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace host::mapper {

struct PolylineOptions {
    double voxel_m = 0.25;           // points are first averaged per square of this side (one pixel at 0.25 m/px)
    double link_m = 0.75;            // voxels closer than this are neighbours along the lane; longer hops cost more
    double corridor_m = 0.35;        // voxels farther than this from the lane's spine are ignored (stubs of branches)
    double bin_m = 0.5;              // spine samples: one averaged vertex per this much arc length
    double simplify_tol_m = 0.03;    // Douglas-Peucker tolerance
    double end_bin_min_share = 0.0;  // end bins with less than this share of the median bin's points are dropped
};

// Orders the points along the longest path through them (two Dijkstra sweeps over the voxel graph), averages
// them per arc-length bin, smooths with a 3-tap moving average (ends kept) and simplifies.
// Returns an empty polyline for fewer than 2 distinct voxels.
std::vector<Eigen::Vector2d> fit_polyline(std::span<const Eigen::Vector2d> points, const PolylineOptions& o = {});

// Cuts a polyline where it turns by more than max_turn_rad between the directions window_m before and after a
// vertex (a lane fitted through a crossing that left one line for the other); one cut per run of such vertices,
// at the sharpest. max_turn_rad <= 0 keeps the line whole. Pieces share the cut vertex.
std::vector<std::vector<Eigen::Vector2d>> split_at_kinks(const std::vector<Eigen::Vector2d>& line, double window_m,
                                                         double max_turn_rad);

// What a fitted line may not do: run across the lines of its own points. Where the spine hops from one painted
// line to a neighbour (junction guidance lines a metre apart fall into one cluster), the points around it run in
// another direction than it does. Samples every step_m: a sample "agrees" when the points within radius_m of it
// are elongated (minor / major spread below 0.25) along it within max_angle_rad, it is "across" when they are
// elongated in a direction farther than that, "open" otherwise (no points, or a blob or a crossing). A stretch
// without an agreeing sample is removed when at least min_across_m and min_share of its samples are across (gaps
// along a line are open, never across, so they stay; a long stretch of the blurred blobs a network gives is open
// with a few across samples where other lines touch it, and stays too). Returns the pieces left, in order; {line}
// when nothing is removed. max_angle_rad <= 0 keeps the line whole. docs/design/mapper.md "Lines across lines".
struct AcrossOptions {
    double radius_m = 0.75;
    double max_angle_rad = 0.5;
    double min_across_m = 0.75;
    double min_share = 0.3;
    double step_m = 0.25;
};
std::vector<std::vector<Eigen::Vector2d>> split_across(const std::vector<Eigen::Vector2d>& line,
                                                       std::span<const Eigen::Vector2d> points, const AcrossOptions& o);

// Douglas-Peucker simplification keeping both ends.
std::vector<Eigen::Vector2d> simplify(const std::vector<Eigen::Vector2d>& line, double tol_m);

double polyline_length(const std::vector<Eigen::Vector2d>& line);

// A polyline's points forwards or backwards, without a copy (join_lanes tries both orientations of every lane:
// reversed copies of all of them were half its memory). Its distance and length are computed over the points in
// view order with the same arithmetic as over a reversed copy, bit for bit.
struct PolylineView {
    std::span<const Eigen::Vector2d> points;
    bool reversed = false;
    size_t size() const { return points.size(); }
    bool empty() const { return points.empty(); }
    const Eigen::Vector2d& operator[](size_t i) const { return reversed ? points[points.size() - 1 - i] : points[i]; }
    const Eigen::Vector2d& front() const { return (*this)[0]; }
    const Eigen::Vector2d& back() const { return (*this)[points.size() - 1]; }
    std::vector<Eigen::Vector2d> copy() const;
};
double polyline_length(const PolylineView& line);

// Closest point of segment a-b to p: its parameter t in [0, 1]; returns the squared distance. The one formula
// behind every point-to-line distance of the mapper (the spatial indexes must agree with it bit for bit).
double segment_distance2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p, double& t);

// Distance from p to the polyline, and the arc length of the closest point.
double distance_to_polyline(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p,
                            double* arc_m = nullptr);
double distance_to_polyline(const PolylineView& line, const Eigen::Vector2d& p, double* arc_m = nullptr);

namespace detail {

// fit_polyline's spine search: shortest path lengths from src over the complete graph of the voxel centres c, a
// hop of length h costing h up to link_m and h^2 / link_m beyond; pred[k] is k's predecessor (-1: src). Among
// equally near unsettled voxels the lowest index settles first. Exposed for its test against the plain loops.
void dense_dijkstra(const std::vector<Eigen::Vector2d>& c, size_t src, double link_m, std::vector<double>& dist,
                    std::vector<int32_t>& pred);

}  // namespace detail

}  // namespace host::mapper
