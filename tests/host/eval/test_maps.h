#pragma once
// Small hand-made maps for the eval tests.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

#include "host/eval/map_metrics.h"

namespace eval_test {

using host::eval::EvalPolyline;
using host::eval::LaneClass;

inline EvalPolyline line(Eigen::Vector2d a, Eigen::Vector2d b, LaneClass cls = LaneClass::kWhiteBroken) {
    return EvalPolyline{{a, b}, cls};
}

// A quarter circle of the given radius around centre, counter-clockwise from angle 0, one point per degree.
inline EvalPolyline arc(Eigen::Vector2d centre, double radius_m, LaneClass cls) {
    EvalPolyline p{{}, cls};
    for (int deg = 0; deg <= 90; ++deg) {
        const double a = deg * std::numbers::pi / 180.0;
        p.points_local.push_back(centre + radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return p;
}

// Four lane lines 3.5 m apart, straight and curved, of all three classes: 4 + 4 + 4 + 2 = ... edges of 5 m
// (the counts are asserted where they matter).
inline std::vector<EvalPolyline> town() {
    return {
        line({0, 0}, {40, 0}, LaneClass::kWhiteSolid),       // 8 edges
        line({0, 3.5}, {40, 3.5}, LaneClass::kWhiteBroken),  // 8 edges
        line({0, 7}, {40, 7}, LaneClass::kYellow),           // 8 edges
        arc({60, 0}, 20.0, LaneClass::kWhiteBroken),         // length 31.4 m: 6 edges
    };
}

inline std::vector<EvalPolyline> shifted(std::vector<EvalPolyline> map, const Eigen::Vector2d& d) {
    for (EvalPolyline& p : map)
        for (Eigen::Vector2d& q : p.points_local) q += d;
    return map;
}

}  // namespace eval_test
