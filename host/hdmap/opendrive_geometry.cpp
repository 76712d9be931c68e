#include "host/hdmap/opendrive_geometry.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace host::hdmap::odr {
namespace {

// 8-point Gauss-Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 8> kGlX{-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                                     0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
constexpr std::array<double, 8> kGlW{0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                                     0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};

// Integral of f over [a, b] by 8-point Gauss-Legendre on n equal pieces.
template <class T, class F>
T gauss_legendre(F f, double a, double b, int n, T sum) {
    const double h = (b - a) / n;
    for (int i = 0; i < n; ++i) {
        const double mid = a + (i + 0.5) * h;
        for (std::size_t k = 0; k < kGlX.size(); ++k) sum += kGlW[k] * f(mid + 0.5 * h * kGlX[k]);
    }
    return sum * (0.5 * h);
}

Eigen::Vector2d local_to_world(const Pose& start, double u, double v) {
    const double c = std::cos(start.hdg_rad), s = std::sin(start.hdg_rad);
    return start.p + Eigen::Vector2d(u * c - v * s, u * s + v * c);
}

// Arc length of the local curve (u(t), v(t)) with derivative d(t) over [0, t].
template <class D>
double curve_length(D deriv, double t) {
    if (t <= 0.0) return 0.0;
    return gauss_legendre([&](double x) { return deriv(x).norm(); }, 0.0, t, 16, 0.0);
}

}  // namespace

Pose arc(const Pose& start, double curvature, double s_m) {
    const double half = 0.5 * curvature * s_m;
    // chord = s * sin(half) / half, along the mean heading: no 1/curvature blow-up for straight-ish arcs.
    const double sinc = std::abs(half) < 1e-8 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
    const double chord = s_m * sinc;
    const double mid = start.hdg_rad + half;
    return {start.p + chord * Eigen::Vector2d(std::cos(mid), std::sin(mid)), start.hdg_rad + 2.0 * half};
}

Pose clothoid(const Pose& start, double curv0, double curv_rate, double s_m) {
    auto heading = [&](double s) { return start.hdg_rad + s * (curv0 + 0.5 * curv_rate * s); };
    // Bound the heading change per piece: the integrand is then a low-degree-like smooth function for which
    // 8-point Gauss-Legendre is exact to rounding.
    const double turn = std::abs(curv0) * std::abs(s_m) + 0.5 * std::abs(curv_rate) * s_m * s_m;
    const int n = std::max(1, static_cast<int>(std::ceil(turn / 0.05)));
    const Eigen::Vector2d d = gauss_legendre(
        [&](double s) {
            const double h = heading(s);
            return Eigen::Vector2d(std::cos(h), std::sin(h));
        },
        0.0, s_m, n, Eigen::Vector2d(Eigen::Vector2d::Zero()));
    return {start.p + d, heading(s_m)};
}

Pose Geometry::at(double ds_m) const {
    const double ds = std::clamp(ds_m, 0.0, length_m);
    switch (kind) {
        case Kind::kLine: return arc(start, 0.0, ds);
        case Kind::kArc: return arc(start, curvature, ds);
        case Kind::kSpiral: {
            const double rate = length_m > 0.0 ? (curv_end - curv_start) / length_m : 0.0;
            return clothoid(start, curv_start, rate, ds);
        }
        case Kind::kPoly3: {
            // v(u) is a function of the local u: find the u whose arc length is ds (Newton, monotone).
            auto deriv = [&](double u) { return Eigen::Vector2d(1.0, b + u * (2.0 * c + 3.0 * d * u)); };
            double u = ds;
            for (int it = 0; it < 30; ++it) {
                const double err = curve_length(deriv, u) - ds;
                u -= err / deriv(u).norm();
                if (std::abs(err) < 1e-10) break;
            }
            const double v = a + u * (b + u * (c + u * d));
            const Eigen::Vector2d t = deriv(u);
            return {local_to_world(start, u, v), start.hdg_rad + std::atan2(t.y(), t.x())};
        }
        case Kind::kParamPoly3: {
            // The standard's p is the parameter itself (arcLength: p = ds; normalized: p = ds / length), as
            // the reference implementations evaluate it.
            const double p = normalized_p ? (length_m > 0.0 ? ds / length_m : 0.0) : ds;
            const double u = aU + p * (bU + p * (cU + p * dU));
            const double v = aV + p * (bV + p * (cV + p * dV));
            const double du = bU + p * (2.0 * cU + 3.0 * dU * p);
            const double dv = bV + p * (2.0 * cV + 3.0 * dV * p);
            return {local_to_world(start, u, v), start.hdg_rad + std::atan2(dv, du)};
        }
    }
    return start;
}

ReferenceLine::ReferenceLine(std::vector<Geometry> geometries) : geometries_(std::move(geometries)) {
    std::stable_sort(geometries_.begin(), geometries_.end(),
                     [](const Geometry& x, const Geometry& y) { return x.s0_m < y.s0_m; });
}

Pose ReferenceLine::at(double s_m) const {
    if (geometries_.empty()) return {};
    auto it = std::upper_bound(geometries_.begin(), geometries_.end(), s_m,
                               [](double s, const Geometry& g) { return s < g.s0_m; });
    const Geometry& g = it == geometries_.begin() ? geometries_.front() : *(it - 1);
    return g.at(s_m - g.s0_m);
}

double eval_piecewise(const std::vector<Cubic>& records, double s) {
    if (records.empty()) return 0.0;
    auto it = std::upper_bound(records.begin(), records.end(), s, [](double v, const Cubic& c) { return v < c.s0; });
    return (it == records.begin() ? records.front() : *(it - 1)).at(s);
}

}  // namespace host::hdmap::odr
