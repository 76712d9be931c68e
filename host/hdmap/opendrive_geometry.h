#pragma once
// OpenDRIVE reference-line geometry (ASAM OpenDRIVE 1.6, section 7 "Geometry") and the cubic polynomials of
// lane offsets and widths. Pure functions, tested against closed forms (tests/host/hdmap/opendrive_test.cpp).
#include <Eigen/Core>
#include <vector>

namespace host::hdmap::odr {

// A point of the reference line: position in the file's projected metres and heading (CCW from +x).
struct Pose {
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    double hdg_rad = 0.0;
};

struct Geometry {
    enum class Kind { kLine, kArc, kSpiral, kPoly3, kParamPoly3 };
    Kind kind = Kind::kLine;
    double s0_m = 0.0;  // start along the road's reference line
    Pose start;
    double length_m = 0.0;
    double curvature = 0.0;                         // arc: 1/m, positive = left turn
    double curv_start = 0.0, curv_end = 0.0;        // spiral: linear curvature over the length
    double a = 0.0, b = 0.0, c = 0.0, d = 0.0;      // poly3: v(u) in the local (u, v) frame
    double aU = 0.0, bU = 0.0, cU = 0.0, dU = 0.0;  // paramPoly3: u(p)
    double aV = 0.0, bV = 0.0, cV = 0.0, dV = 0.0;  // paramPoly3: v(p)
    bool normalized_p = false;                      // paramPoly3 pRange: "normalized" p in [0, 1], else
                                                    // "arcLength" p in [0, length]

    // The pose at ds metres from the start (0 <= ds <= length_m).
    Pose at(double ds_m) const;
};

// A clothoid (Euler spiral) with curvature k(s) = curv0 + curv_rate * s from the given start pose, evaluated by
// Gauss-Legendre quadrature on pieces over which the heading turns at most ~0.05 rad (error ~1e-13 m).
Pose clothoid(const Pose& start, double curv0, double curv_rate, double s_m);
// A circular arc (or a line for curvature 0) by the chord formula, stable as curvature -> 0.
Pose arc(const Pose& start, double curvature, double s_m);

// The reference line of a road: geometries sorted by s0_m.
class ReferenceLine {
public:
    explicit ReferenceLine(std::vector<Geometry> geometries);
    Pose at(double s_m) const;  // clamped to [first s0, last s0 + length]
    const std::vector<Geometry>& geometries() const { return geometries_; }

private:
    std::vector<Geometry> geometries_;
};

// a + b ds + c ds^2 + d ds^3 with ds = s - s0 (laneOffset, width records).
struct Cubic {
    double s0 = 0.0, a = 0.0, b = 0.0, c = 0.0, d = 0.0;
    double at(double s) const {
        const double ds = s - s0;
        return a + ds * (b + ds * (c + ds * d));
    }
};
// The record in effect at s: the last one with s0 <= s (the first one before it); 0 when empty.
double eval_piecewise(const std::vector<Cubic>& records, double s);

}  // namespace host::hdmap::odr
