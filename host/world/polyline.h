#pragma once
// Small polyline tools in the local metric frame (metres), used by the scene, the town generator and the
// OSM simulation.
#include <Eigen/Core>
#include <vector>

namespace host::world {

using Polyline = std::vector<Eigen::Vector2d>;

double length_m(const Polyline& line);
// Cumulative arc length at every vertex (s[0] = 0).
std::vector<double> arc_lengths(const Polyline& line);
// The point and unit tangent at arc length s_m (clamped to the line).
Eigen::Vector2d point_at(const Polyline& line, const std::vector<double>& s, double s_m);
Eigen::Vector2d tangent_at(const Polyline& line, const std::vector<double>& s, double s_m);
// Vertices every step_m along the line (the end point always kept).
Polyline resample(const Polyline& line, double step_m);
// The part of the line between arc lengths s0_m and s1_m (s0 < s1), end points interpolated.
Polyline sub_line(const Polyline& line, const std::vector<double>& s, double s0_m, double s1_m);
// Offsets every vertex by offset_m(i) along the left normal (+90 degrees from the local direction).
Polyline offset_line(const Polyline& line, const std::vector<double>& offset_m);
Polyline offset_line(const Polyline& line, double offset_m);
// The left unit normal at every vertex (averaged over the adjacent segments).
std::vector<Eigen::Vector2d> left_normals(const Polyline& line);
// Douglas-Peucker: the vertices kept so that no dropped vertex is farther than eps_m from the simplified line.
Polyline douglas_peucker(const Polyline& line, double eps_m);
// The distance from p to the line (its segments).
double distance_to(const Polyline& line, const Eigen::Vector2d& p);
double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p);
// Reversed copy.
Polyline reversed(Polyline line);
// A cubic Bezier from p0 leaving along unit d0 to p3 arriving along unit d3, sampled about every step_m.
Polyline hermite(const Eigen::Vector2d& p0, const Eigen::Vector2d& d0, const Eigen::Vector2d& p3,
                 const Eigen::Vector2d& d3, double step_m);

}  // namespace host::world
