#pragma once
// Internal to host/lanelet: small polyline tools in the local metric frame and a uniform grid over segments.
#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

namespace host::lanelet::detail {

using Polyline = std::vector<Eigen::Vector2d>;

// prefix followed by n ("b12"): ids of the boundaries and lanes made. (Out of line: GCC 12's -Wrestrict
// misfires on an inlined "literal" + std::to_string.)
std::string numbered(const char* prefix, long long n);

double length_m(const Polyline& line);
std::vector<double> arc_lengths(const Polyline& line);
// Consecutive points closer than eps_m dropped (the last point kept).
Polyline dedupe(const Polyline& line, double eps_m = 1e-6);
// Points at arc lengths 0, step, 2 step, ... and the end point (the last gap shorter, or merged when < step/4).
Polyline resample(const Polyline& line, double step_m);
// A moving average over 2 * half + 1 points whose window shrinks symmetrically at the ends, so the ends stay.
Polyline smooth(const Polyline& line, int half);
// The unit direction at every vertex (central differences; one-sided at the ends).
std::vector<Eigen::Vector2d> tangents(const Polyline& line);
inline Eigen::Vector2d left_normal(const Eigen::Vector2d& d) { return {-d.y(), d.x()}; }
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
// The direction of the line at distance along_m from its start (from the start point to that point).
Eigen::Vector2d direction_from_start(const Polyline& line, double along_m);
// Distance from p to the line; arc length of the closest point in *s_m.
double distance_to(const Polyline& line, const Eigen::Vector2d& p, double* s_m = nullptr);
// A cubic Bezier from p0 leaving along unit d0 to p3 arriving along unit d3, handles of 0.4 x the chord (near
// circular for a right angle; host/world's junction lanes use the same) or handle_m when >= 0, sampled about
// every step_m; its first and last points are exactly p0 and p3.
Polyline bezier(const Eigen::Vector2d& p0, const Eigen::Vector2d& d0, const Eigen::Vector2d& p3,
                const Eigen::Vector2d& d3, double step_m, double handle_m = -1.0);
// Douglas-Peucker keeping both ends exactly.
Polyline simplify(const Polyline& line, double eps_m);
// Where the line o + u * dir meets segment a-b: u and the segment parameter t in [0, 1]; false if parallel.
bool ray_hits_segment(const Eigen::Vector2d& o, const Eigen::Vector2d& dir, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b, double& u, double& t);
// Resamples both lines to n points by relative arc length and averages them.
Polyline midline(const Polyline& a, const Polyline& b, int n);

// A uniform grid of axis-aligned boxes (items are indices of the caller's segments).
class BoxGrid {
public:
    explicit BoxGrid(double cell_m = 16.0) : cell_m_(cell_m) {}
    void add(int item, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);
    // Items whose box meets [lo, hi], sorted, each once.
    void query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::vector<int>& out) const;

private:
    static long long key(long long ix, long long iy) { return (ix << 32) ^ (iy & 0xffffffffLL); }
    double cell_m_;
    std::unordered_map<long long, std::vector<int>> cells_;
    std::vector<Eigen::Vector2d> lo_, hi_;  // per item (grown as items are added)
};

}  // namespace host::lanelet::detail
