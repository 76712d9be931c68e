// The spine search of fit_polyline (detail::dense_dijkstra) against the plain O(n^2) loops it replaced: the same
// distances and predecessors bit for bit, ties included (voxel centres on a grid give many equal distances).
#include "host/mapper/polyline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace {

// The plain loops: settle the lowest-index unsettled voxel of least distance, relax every unsettled one.
void plain_dijkstra(const std::vector<Eigen::Vector2d>& c, size_t src, double link_m, std::vector<double>& dist,
                    std::vector<int32_t>& pred) {
    const size_t n = c.size();
    dist.assign(n, std::numeric_limits<double>::infinity());
    pred.assign(n, -1);
    std::vector<uint8_t> done(n, 0);
    dist[src] = 0.0;
    for (size_t it = 0; it < n; ++it) {
        size_t u = n;
        for (size_t k = 0; k < n; ++k)
            if (!done[k] && (u == n || dist[k] < dist[u])) u = k;
        if (u == n) break;
        done[u] = 1;
        for (size_t k = 0; k < n; ++k) {
            if (done[k]) continue;
            const double d = (c[k] - c[u]).norm();
            const double w = d <= link_m ? d : d * d / link_m;
            if (dist[u] + w < dist[k]) {
                dist[k] = dist[u] + w;
                pred[k] = static_cast<int32_t>(u);
            }
        }
    }
}

void expect_same(const std::vector<Eigen::Vector2d>& c, size_t src, double link_m) {
    std::vector<double> d0, d1;
    std::vector<int32_t> p0, p1;
    plain_dijkstra(c, src, link_m, d0, p0);
    host::mapper::detail::dense_dijkstra(c, src, link_m, d1, p1);
    ASSERT_EQ(d1.size(), d0.size());
    for (size_t k = 0; k < c.size(); ++k) {
        EXPECT_EQ(d1[k], d0[k]) << "voxel " << k << " of " << c.size();  // exact: the same operations
        EXPECT_EQ(p1[k], p0[k]) << "voxel " << k << " of " << c.size();
    }
}

TEST(Polyline, SpineSearchEqualsThePlainLoops) {
    std::mt19937 rng(7);
    for (const size_t n : {1u, 2u, 3u, 5u, 17u, 64u, 301u, 1000u}) {
        // Points along a noisy curve with gaps (long hops), and a grid of voxel centres (exact ties).
        std::vector<Eigen::Vector2d> curve, grid;
        std::normal_distribution<double> noise(0.0, 0.15);
        for (size_t k = 0; k < n; ++k) {
            const double s = 0.3 * static_cast<double>(k) + (k > n / 2 ? 2.0 : 0.0);
            curve.emplace_back(s + noise(rng), 0.02 * s * s + noise(rng));
            grid.emplace_back(0.25 * static_cast<double>(k % 7), 0.25 * static_cast<double>(k / 7));
        }
        std::shuffle(curve.begin(), curve.end(), rng);
        for (const size_t src : {size_t{0}, n / 2, n - 1}) {
            expect_same(curve, src, 0.75);
            expect_same(grid, src, 0.75);
            expect_same(grid, src, 0.2);  // every hop long: d^2 / link_m everywhere
        }
    }
}

}  // namespace
