#include "host/mapper/dbscan.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <thread>

#include "host/mapper/error.h"
#include "test_points.h"

using host::mapper::dbscan;
using host::mapper::dbscan_brute_force;
using host::mapper::DbscanResult;

namespace {

// Checks a against the definition b on every count that matters: the same core points and noise, the same
// partition of the core points, and each border point in a cluster of one of its core neighbours.
void expect_valid_against(const std::vector<double>& xy, double eps, const DbscanResult& a, const DbscanResult& b) {
    const size_t n = xy.size() / 2;
    ASSERT_EQ(a.labels.size(), n);
    ASSERT_EQ(a.is_core, b.is_core);
    ASSERT_EQ(a.n_clusters, b.n_clusters);
    std::map<int32_t, int32_t> a_to_b, b_to_a;
    for (size_t i = 0; i < n; ++i) {
        ASSERT_EQ(a.labels[i] < 0, b.labels[i] < 0) << "noise differs at point " << i;
        if (!a.is_core[i]) continue;
        const auto [ita, new_a] = a_to_b.emplace(a.labels[i], b.labels[i]);
        const auto [itb, new_b] = b_to_a.emplace(b.labels[i], a.labels[i]);
        ASSERT_EQ(ita->second, b.labels[i]) << "core point " << i << " in a different partition";
        ASSERT_EQ(itb->second, a.labels[i]) << "core point " << i << " in a different partition";
    }
    for (size_t i = 0; i < n; ++i) {
        if (a.is_core[i] || a.labels[i] < 0) continue;
        bool ok = false;
        for (size_t j = 0; j < n && !ok; ++j) {
            const double dx = xy[2 * i] - xy[2 * j], dy = xy[2 * i + 1] - xy[2 * j + 1];
            ok = a.is_core[j] && a.labels[j] == a.labels[i] && dx * dx + dy * dy <= eps * eps;
        }
        ASSERT_TRUE(ok) << "border point " << i << " has no core neighbour in its cluster";
    }
}

void expect_matches_brute_force(const std::vector<double>& xy, double eps, int min_pts, int threads = 2) {
    const size_t n = xy.size() / 2;
    const DbscanResult fast = dbscan(xy.data(), n, eps, min_pts, threads);
    const DbscanResult ref = dbscan_brute_force(xy.data(), n, eps, min_pts);
    expect_valid_against(xy, eps, fast, ref);
    // The numbering and the border rule are scikit-learn's, so the labels agree exactly.
    EXPECT_EQ(fast.labels, ref.labels);
}

}  // namespace

TEST(Dbscan, MatchesBruteForceOnUniformPoints) {
    uint32_t seed = 1;
    for (size_t n : {2u, 13u, 127u, 1000u, 3000u})
        for (double eps : {0.3, 1.0, 2.5})
            for (int min_pts : {1, 2, 4, 6, 10}) {
                SCOPED_TRACE("n=" + std::to_string(n) + " eps=" + std::to_string(eps) +
                             " min_pts=" + std::to_string(min_pts));
                expect_matches_brute_force(mapper_test::uniform_points(n, 40.0, seed++), eps, min_pts);
            }
}

TEST(Dbscan, MatchesBruteForceOnLanePoints) {
    for (uint32_t seed : {7u, 8u}) {
        const std::vector<double> xy = mapper_test::lane_points(8000, seed);
        expect_matches_brute_force(xy, 0.5, 6);
        expect_matches_brute_force(xy, 0.3, 4);
        expect_matches_brute_force(xy, 2.0, 10);
    }
}

TEST(Dbscan, ThreadCountDoesNotChangeTheResult) {
    const std::vector<double> xy = mapper_test::lane_points(60000, 3);
    const DbscanResult one = dbscan(xy.data(), xy.size() / 2, 0.5, 6, 1);
    for (int threads : {2, 3, 4}) {
        const DbscanResult many = dbscan(xy.data(), xy.size() / 2, 0.5, 6, threads);
        EXPECT_EQ(one.labels, many.labels) << threads;
        EXPECT_EQ(one.is_core, many.is_core) << threads;
    }
}

TEST(Dbscan, ConcurrentCallersGetTheSameResult) {
    // Calls share one pool of parked worker threads; a caller that finds it busy runs on its own threads.
    const std::vector<double> xy = mapper_test::lane_points(20000, 5);
    const DbscanResult one = dbscan(xy.data(), xy.size() / 2, 0.5, 6, 1);
    std::vector<DbscanResult> results(4);
    std::vector<std::thread> callers;
    for (size_t t = 0; t < results.size(); ++t)
        callers.emplace_back([&, t] {
            for (int rep = 0; rep < 5; ++rep) results[t] = dbscan(xy.data(), xy.size() / 2, 0.5, 6, 2);
        });
    for (std::thread& c : callers) c.join();
    for (const DbscanResult& r : results) {
        EXPECT_EQ(r.labels, one.labels);
        EXPECT_EQ(r.is_core, one.is_core);
    }
}

TEST(Dbscan, EmptyAndSinglePoint) {
    const DbscanResult empty = dbscan(nullptr, 0, 1.0, 3);
    EXPECT_TRUE(empty.labels.empty());
    EXPECT_EQ(empty.n_clusters, 0);
    const double p[2] = {3.0, -4.0};
    const DbscanResult lone = dbscan(p, 1, 1.0, 2);
    EXPECT_EQ(lone.labels, std::vector<int32_t>{-1});
    const DbscanResult alone_core = dbscan(p, 1, 1.0, 1);
    EXPECT_EQ(alone_core.labels, std::vector<int32_t>{0});
    EXPECT_EQ(alone_core.is_core, std::vector<uint8_t>{1});
}

TEST(Dbscan, AllDuplicates) {
    std::vector<double> xy;
    for (int i = 0; i < 50; ++i) xy.insert(xy.end(), {1e5 + 0.25, -7.5});
    for (double eps : {1e-9, 1.0}) {
        const DbscanResult r = dbscan(xy.data(), 50, eps, 50);
        EXPECT_EQ(r.n_clusters, 1);
        EXPECT_EQ(r.labels, std::vector<int32_t>(50, 0));
        const DbscanResult none = dbscan(xy.data(), 50, eps, 51);
        EXPECT_EQ(none.labels, std::vector<int32_t>(50, -1));
    }
}

TEST(Dbscan, TinyAndHugeEps) {
    const std::vector<double> xy = mapper_test::uniform_points(500, 10.0, 11);
    // Tiny: every point alone; only min_pts 1 makes clusters, one per point.
    expect_matches_brute_force(xy, 1e-9, 1);
    expect_matches_brute_force(xy, 1e-9, 2);
    EXPECT_EQ(dbscan(xy.data(), 500, 1e-9, 1).n_clusters, 500);
    // Huge: one cell, one cluster.
    expect_matches_brute_force(xy, 1e9, 6);
    EXPECT_EQ(dbscan(xy.data(), 500, 1e9, 500).n_clusters, 1);
}

TEST(Dbscan, TiesAtExactlyEpsAreNeighbours) {
    // An integer lattice with eps 1: every horizontal and vertical neighbour is at distance exactly eps.
    std::vector<double> xy;
    for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x) xy.insert(xy.end(), {x * 1.0, y * 1.0});
    for (int min_pts : {3, 4, 5, 6}) expect_matches_brute_force(xy, 1.0, min_pts);
    const DbscanResult r = dbscan(xy.data(), xy.size() / 2, 1.0, 4);
    EXPECT_EQ(r.n_clusters, 1);
    EXPECT_EQ(r.is_core[0], 0);  // a corner has 3 neighbours, itself included
    EXPECT_EQ(r.labels[0], 0);   // but its edge neighbours (4) are core
}

TEST(Dbscan, GridTooFineForOneKeyStillExact) {
    // 1e-6 m eps over a 1 km extent: ~1.4e9 cells per axis, more than one 64-bit key holds with the index.
    std::vector<double> xy = mapper_test::uniform_points(300, 1000.0, 5);
    const size_t base = xy.size();
    for (size_t i = 0; i < base; i += 2)
        for (int k = 1; k <= 3; ++k) xy.insert(xy.end(), {xy[i] + 4e-7 * k, xy[i + 1]});
    expect_matches_brute_force(xy, 1e-6, 3);
    expect_matches_brute_force(xy, 1e-6, 5);
}

TEST(Dbscan, AcceptsEigenPoints) {
    const std::vector<double> xy = mapper_test::lane_points(2000, 4);
    std::vector<Eigen::Vector2d> pts(xy.size() / 2);
    for (size_t i = 0; i < pts.size(); ++i) pts[i] = {xy[2 * i], xy[2 * i + 1]};
    EXPECT_EQ(dbscan(pts, 0.5, 6).labels, dbscan(xy.data(), pts.size(), 0.5, 6).labels);
}

TEST(Dbscan, RejectsBadInput) {
    const double p[4] = {0.0, 0.0, std::nan(""), 1.0};
    EXPECT_THROW(dbscan(p, 2, 1.0, 2), host::mapper::Error);
    EXPECT_THROW(dbscan(p, 1, 0.0, 2), host::mapper::Error);
    EXPECT_THROW(dbscan(p, 1, -1.0, 2), host::mapper::Error);
    EXPECT_THROW(dbscan(p, 1, 1.0, 0), host::mapper::Error);
    EXPECT_THROW(dbscan(p, 1, 1.0, 2, 0), host::mapper::Error);
    const double far[4] = {0.0, 0.0, 1e6, 1e6};
    EXPECT_THROW(dbscan(far, 2, 1e-9, 2), host::mapper::Error);  // eps below the coordinates' resolution
}
