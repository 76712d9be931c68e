#pragma once
// Exact DBSCAN of 2D points (Ester et al. 1996) on a grid hash, with the semantics of scikit-learn's DBSCAN:
//  - q is a neighbour of p when (px - qx)^2 + (py - qy)^2 <= eps_m^2 (evaluated in double precision);
//  - p is a core point when it has at least min_pts neighbours, p itself counted;
//  - two core points are in the same cluster when a chain of core points, each a neighbour of the next,
//    joins them; a non-core point with a core neighbour is a border point, every other point is noise.
// Clusters are numbered 0, 1, ... in the order of their smallest core-point index, and a border point gets the
// smallest-numbered cluster among its core neighbours. This is exactly the labelling scikit-learn produces
// (its depth-first expansion visits points in index order), so results compare label for label.
// See docs/design/mapper.md "DBSCAN".
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace host::mapper {

struct DbscanResult {
    std::vector<int32_t> labels;   // per input point: cluster id in [0, n_clusters), or -1 for noise
    std::vector<uint8_t> is_core;  // per input point: 1 for a core point
    int32_t n_clusters = 0;
};

// xy: n points, interleaved x, y (metres, any frame). eps_m > 0, min_pts >= 1, threads >= 1 (capped by the work).
// Throws host::mapper::Error on non-finite coordinates, bad parameters, more than 2^32 - 2 points, or an eps_m
// below the resolution of the coordinates (about 1e-13 of their extent).
DbscanResult dbscan(const double* xy, size_t n, double eps_m, int min_pts, int threads = 2);
DbscanResult dbscan(std::span<const Eigen::Vector2d> points, double eps_m, int min_pts, int threads = 2);

// The O(n^2) definition, for tests and tiny inputs: same semantics and the same labels as dbscan().
DbscanResult dbscan_brute_force(const double* xy, size_t n, double eps_m, int min_pts);

}  // namespace host::mapper
