// host/world BoxGrid against brute force: small and huge item boxes, items kilometres apart, small and
// whole-region queries.
#include <gtest/gtest.h>

#include <random>

#include "host/world/scene.h"

namespace {

using host::world::BoxGrid;

TEST(BoxGrid, EqualsBruteForce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> pos(-300000.0, 300000.0), cluster(-50.0, 50.0), u(0, 1);
    std::vector<Eigen::Vector2d> lo, hi;
    for (int i = 0; i < 3000; ++i) {
        // Most items in a few clusters far apart (a long sparse region), some anywhere, a few huge.
        const Eigen::Vector2d c = i % 10 == 0 ? Eigen::Vector2d(pos(rng), pos(rng))
                                              : Eigen::Vector2d(100000.0 * (i % 7), -80000.0 * (i % 3)) +
                                                    Eigen::Vector2d(cluster(rng), cluster(rng));
        const double size_m = i % 97 == 0 ? 40000.0 * u(rng) : 30.0 * u(rng);
        lo.push_back(c);
        hi.push_back(c + Eigen::Vector2d(size_m * u(rng), size_m * u(rng)));
    }
    const BoxGrid grid(lo, hi, 16.0);
    std::vector<int> got;
    for (int q = 0; q < 2000; ++q) {
        const Eigen::Vector2d a = q % 2 ? lo[static_cast<std::size_t>(q)] + Eigen::Vector2d(cluster(rng), cluster(rng))
                                        : Eigen::Vector2d(pos(rng), pos(rng));
        const double size_m = q % 50 == 0 ? 700000.0 : 60.0 * u(rng);
        const Eigen::Vector2d b = a + Eigen::Vector2d(size_m, size_m * u(rng));
        grid.query(a, b, got);
        std::vector<int> want;
        for (std::size_t i = 0; i < lo.size(); ++i)
            if (lo[i].x() <= b.x() && hi[i].x() >= a.x() && lo[i].y() <= b.y() && hi[i].y() >= a.y())
                want.push_back(static_cast<int>(i));
        ASSERT_EQ(got, want) << "query " << q;
    }
}

TEST(BoxGrid, EmptyGridFindsNothing) {
    const BoxGrid grid({}, {}, 16.0);
    std::vector<int> got{1};
    grid.query({0, 0}, {1e6, 1e6}, got);
    EXPECT_TRUE(got.empty());
}

}  // namespace
