// split_across: a fitted line is cut where it runs across the lines of its own points, and only there.
// The spine search of fit_polyline (detail::dense_dijkstra) against the plain O(n^2) loops it replaced: the same
// distances and predecessors bit for bit, ties included (voxel centres on a grid give many equal distances).
#include "host/mapper/polyline.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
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

// Points of a painted line from a to b, every 0.1 m, two pixels wide (as a lane image gives them).
void paint(std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const Eigen::Vector2d d = b - a, n = Eigen::Vector2d(-d.y(), d.x()).normalized() * 0.06;
    const int steps = static_cast<int>(d.norm() / 0.1);
    for (int k = 0; k <= steps; ++k) {
        const Eigen::Vector2d c = a + d * (static_cast<double>(k) / steps);
        pts.push_back(c + n);
        pts.push_back(c - n);
    }
}

double total_length(const std::vector<std::vector<Eigen::Vector2d>>& pieces) {
    double l = 0.0;
    for (const auto& p : pieces) l += host::mapper::polyline_length(p);
    return l;
}

TEST(Polyline, SplitAcrossRemovesAHopBetweenLines) {
    // Two parallel lines 1.2 m apart; the fitted line follows the lower one to x = 10, hops over to the upper
    // one by x = 11 and follows it: the hop goes, both runs stay (each within a sample of where it leaves).
    std::vector<Eigen::Vector2d> pts;
    paint(pts, {0.0, 0.0}, {20.0, 0.0});
    paint(pts, {0.0, 1.2}, {20.0, 1.2});
    const std::vector<Eigen::Vector2d> line = {{0.0, 0.0}, {10.0, 0.0}, {11.0, 1.2}, {20.0, 1.2}};
    const host::mapper::AcrossOptions o;
    const auto pieces = host::mapper::split_across(line, pts, o);
    ASSERT_EQ(pieces.size(), 2u);
    EXPECT_LT((pieces[0].front() - line[0]).norm(), 1e-12);
    EXPECT_NEAR(pieces[0].back().y(), 0.0, 1e-12);
    EXPECT_GT(pieces[0].back().x(), 9.0);
    EXPECT_LT((pieces[1].back() - line[3]).norm(), 1e-12);
    EXPECT_NEAR(pieces[1].front().y(), 1.2, 1e-12);
    EXPECT_LT(pieces[1].front().x(), 12.0);
    // Off: whole.
    host::mapper::AcrossOptions off = o;
    off.max_angle_rad = 0.0;
    EXPECT_EQ(host::mapper::split_across(line, pts, off).size(), 1u);
}

TEST(Polyline, SplitAcrossRemovesALineDrawnAcrossALadder) {
    // A line drawn straight north through the ends of four east-west lines 1.5 m apart (a junction's guidance
    // lines): it follows none of them, nothing is left of it.
    std::vector<Eigen::Vector2d> pts;
    for (int k = 0; k < 4; ++k) paint(pts, {-3.0, 1.5 * k}, {0.3, 1.5 * k});
    const std::vector<Eigen::Vector2d> line = {{0.0, -0.2}, {0.0, 4.7}};
    EXPECT_TRUE(host::mapper::split_across(line, pts, {}).empty());
}

TEST(Polyline, SplitAcrossKeepsGapsCrossingsAndCurves) {
    const host::mapper::AcrossOptions o;
    // Dashes 3 m long, 3 m apart: the line through them is one line (its gaps are open, never across).
    std::vector<Eigen::Vector2d> dashes;
    for (int k = 0; k < 5; ++k) paint(dashes, {6.0 * k, 0.0}, {6.0 * k + 3.0, 0.0});
    const std::vector<Eigen::Vector2d> straight = {{0.0, 0.0}, {27.0, 0.0}};
    ASSERT_EQ(host::mapper::split_across(straight, dashes, o).size(), 1u);
    EXPECT_EQ(host::mapper::split_across(straight, dashes, o)[0], straight);
    // Through a crossing at 50 degrees, straight along one of the two lines.
    std::vector<Eigen::Vector2d> x;
    paint(x, {0.0, 0.0}, {20.0, 0.0});
    const double a = 50.0 * M_PI / 180.0;
    paint(x, {10.0 - 6.0 * std::cos(a), -6.0 * std::sin(a)}, {10.0 + 6.0 * std::cos(a), 6.0 * std::sin(a)});
    const std::vector<Eigen::Vector2d> along = {{0.0, 0.0}, {20.0, 0.0}};
    EXPECT_EQ(host::mapper::split_across(along, x, o).size(), 1u);
    // A 10 m radius curve fitted through its own points.
    std::vector<Eigen::Vector2d> arc_pts, arc;
    for (double t = 0.0; t <= 1.5; t += 0.05) arc.push_back({10.0 * std::sin(t), 10.0 - 10.0 * std::cos(t)});
    for (size_t i = 1; i < arc.size(); ++i) paint(arc_pts, arc[i - 1], arc[i]);
    const auto kept = host::mapper::split_across(arc, arc_pts, o);
    ASSERT_EQ(kept.size(), 1u);
    EXPECT_NEAR(total_length(kept), host::mapper::polyline_length(arc), 1e-9);
}

}  // namespace
