#include "host/world/polyline.h"

#include <algorithm>
#include <cmath>

namespace host::world {

double length_m(const Polyline& line) {
    double l = 0.0;
    for (std::size_t i = 1; i < line.size(); ++i) l += (line[i] - line[i - 1]).norm();
    return l;
}

std::vector<double> arc_lengths(const Polyline& line) {
    std::vector<double> s(line.size(), 0.0);
    for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    return s;
}

namespace {
std::size_t segment_at(const std::vector<double>& s, double s_m) {
    const auto it = std::upper_bound(s.begin(), s.end(), s_m);
    std::size_t i = it == s.begin() ? 0 : static_cast<std::size_t>(it - s.begin()) - 1;
    return std::min(i, s.size() >= 2 ? s.size() - 2 : 0);
}
}  // namespace

Eigen::Vector2d point_at(const Polyline& line, const std::vector<double>& s, double s_m) {
    if (line.size() == 1) return line[0];
    s_m = std::clamp(s_m, 0.0, s.back());
    const std::size_t i = segment_at(s, s_m);
    const double len = s[i + 1] - s[i];
    const double t = len > 0 ? (s_m - s[i]) / len : 0.0;
    return line[i] + t * (line[i + 1] - line[i]);
}

Eigen::Vector2d tangent_at(const Polyline& line, const std::vector<double>& s, double s_m) {
    if (line.size() < 2) return {1.0, 0.0};
    const std::size_t i = segment_at(s, std::clamp(s_m, 0.0, s.back()));
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double n = d.norm();
    return n > 0 ? Eigen::Vector2d(d / n) : Eigen::Vector2d(1.0, 0.0);
}

Polyline resample(const Polyline& line, double step_m) {
    if (line.size() < 2) return line;
    const std::vector<double> s = arc_lengths(line);
    const double total = s.back();
    const int n = std::max(1, static_cast<int>(std::ceil(total / step_m - 1e-9)));
    Polyline out;
    out.reserve(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) out.push_back(point_at(line, s, total * k / n));
    return out;
}

Polyline sub_line(const Polyline& line, const std::vector<double>& s, double s0_m, double s1_m) {
    Polyline out{point_at(line, s, s0_m)};
    for (std::size_t i = 0; i < line.size(); ++i)
        if (s[i] > s0_m + 1e-6 && s[i] < s1_m - 1e-6) out.push_back(line[i]);
    out.push_back(point_at(line, s, s1_m));
    return out;
}

std::vector<Eigen::Vector2d> left_normals(const Polyline& line) {
    std::vector<Eigen::Vector2d> n(line.size(), Eigen::Vector2d(0, 1));
    for (std::size_t i = 0; i < line.size(); ++i) {
        Eigen::Vector2d d = Eigen::Vector2d::Zero();
        if (i + 1 < line.size()) d += (line[i + 1] - line[i]).normalized();
        if (i > 0) d += (line[i] - line[i - 1]).normalized();
        if (d.norm() < 1e-9 && i + 1 < line.size()) d = line[i + 1] - line[i];
        if (d.norm() < 1e-12) continue;
        d.normalize();
        n[i] = {-d.y(), d.x()};
    }
    return n;
}

Polyline offset_line(const Polyline& line, const std::vector<double>& offset_m) {
    const std::vector<Eigen::Vector2d> n = left_normals(line);
    Polyline out(line.size());
    for (std::size_t i = 0; i < line.size(); ++i) out[i] = line[i] + offset_m[i] * n[i];
    return out;
}

Polyline offset_line(const Polyline& line, double offset_m) {
    return offset_line(line, std::vector<double>(line.size(), offset_m));
}

double distance_to_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p) {
    const Eigen::Vector2d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).norm();
}

double distance_to(const Polyline& line, const Eigen::Vector2d& p) {
    if (line.size() == 1) return (line[0] - p).norm();
    double best = 1e300;
    for (std::size_t i = 1; i < line.size(); ++i) best = std::min(best, distance_to_segment(line[i - 1], line[i], p));
    return best;
}

namespace {
void dp_recurse(const Polyline& line, std::size_t i0, std::size_t i1, double eps_m, std::vector<bool>& keep) {
    double worst = -1.0;
    std::size_t at = i0;
    for (std::size_t i = i0 + 1; i < i1; ++i) {
        const double d = distance_to_segment(line[i0], line[i1], line[i]);
        if (d > worst) worst = d, at = i;
    }
    if (worst > eps_m) {
        keep[at] = true;
        dp_recurse(line, i0, at, eps_m, keep);
        dp_recurse(line, at, i1, eps_m, keep);
    }
}
}  // namespace

Polyline douglas_peucker(const Polyline& line, double eps_m) {
    if (line.size() <= 2) return line;
    std::vector<bool> keep(line.size(), false);
    keep.front() = keep.back() = true;
    // A closed line (a loop) would collapse to one segment: split it at its farthest vertex first.
    std::size_t split = line.size() - 1;
    if ((line.front() - line.back()).norm() < 1e-6) {
        double far = -1;
        for (std::size_t i = 1; i + 1 < line.size(); ++i)
            if ((line[i] - line[0]).norm() > far) far = (line[i] - line[0]).norm(), split = i;
        keep[split] = true;
        dp_recurse(line, 0, split, eps_m, keep);
        dp_recurse(line, split, line.size() - 1, eps_m, keep);
    } else {
        dp_recurse(line, 0, line.size() - 1, eps_m, keep);
    }
    Polyline out;
    for (std::size_t i = 0; i < line.size(); ++i)
        if (keep[i]) out.push_back(line[i]);
    return out;
}

Polyline reversed(Polyline line) {
    std::reverse(line.begin(), line.end());
    return line;
}

Polyline hermite(const Eigen::Vector2d& p0, const Eigen::Vector2d& d0, const Eigen::Vector2d& p3,
                 const Eigen::Vector2d& d3, double step_m) {
    const double chord = (p3 - p0).norm();
    // Handles of a third of the chord give near-circular arcs for 90-degree turns.
    const double h = 0.4 * chord;
    const Eigen::Vector2d p1 = p0 + h * d0, p2 = p3 - h * d3;
    const int n = std::max(2, static_cast<int>(std::ceil(1.3 * chord / step_m)));
    Polyline out;
    out.reserve(static_cast<std::size_t>(n) + 1);
    for (int k = 0; k <= n; ++k) {
        const double t = static_cast<double>(k) / n, u = 1.0 - t;
        out.push_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
    }
    return out;
}

}  // namespace host::world
