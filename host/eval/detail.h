#pragma once
// Polyline helpers shared by the edge splitters (not part of the public API).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "host/eval/map_metrics.h"

namespace host::eval::detail {

// The polyline without consecutive repeats; throws host::eval::Error (naming `function` and the polyline's
// index) on a non-finite point.
std::vector<Eigen::Vector2d> distinct_points(const std::vector<Eigen::Vector2d>& points, size_t polyline,
                                             const char* function);

// Cumulative arc length at each point (arc[0] = 0).
std::vector<double> arc_lengths(const std::vector<Eigen::Vector2d>& pts);

// Cuts at increasing arc positions cuts[0] = 0 < ... < cuts.back() = length -> one edge per consecutive pair.
void append_edges_at(const std::vector<Eigen::Vector2d>& pts, const std::vector<double>& arc,
                     const std::vector<double>& cuts, LaneClass cls, int32_t polyline, std::vector<Edge>& out);

// n = max(1, round(length / edge_length_m)) equal pieces of [from, to]: the interior cuts, appended.
void append_equal_cuts(double from, double to, double edge_length_m, std::vector<double>& cuts);

// One EdgeLine per distinct Edge::polyline, sorted by it: the sum of its edges' lengths, its first edge's class.
std::vector<EdgeLine> lines_of_edges(const std::vector<Edge>& edges);

}  // namespace host::eval::detail
