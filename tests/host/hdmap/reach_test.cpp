// reach_masks (64 seed sets a pass) against one plain depth-first search per seed set.
#include <gtest/gtest.h>

#include <random>

#include "host/hdmap/map.h"
#include "host/hdmap/reach.h"

namespace hm = host::hdmap;

namespace {

// The reference: one search per seed set, the way the routing checks used to run.
std::vector<char> reach_one(const std::vector<std::vector<int32_t>>& succ, const std::vector<int32_t>& seeds,
                            hm::SeedMode mode) {
    const auto n = static_cast<int32_t>(succ.size());
    std::vector<char> seen(succ.size(), 0);
    std::vector<int32_t> stack;
    for (const int32_t s : seeds) {
        if (s < 0 || s >= n) continue;
        if (mode == hm::SeedMode::kSeedsReached) {
            stack.push_back(s);
        } else {
            for (const int32_t t : succ[static_cast<size_t>(s)])
                if (t >= 0 && t < n) stack.push_back(t);
        }
    }
    while (!stack.empty()) {
        const int32_t l = stack.back();
        stack.pop_back();
        if (seen[static_cast<size_t>(l)]) continue;
        seen[static_cast<size_t>(l)] = 1;
        for (const int32_t t : succ[static_cast<size_t>(l)])
            if (t >= 0 && t < n && !seen[static_cast<size_t>(t)]) stack.push_back(t);
    }
    return seen;
}

}  // namespace

TEST(ReachMasks, EqualsOneSearchPerSeedSetOnRandomGraphs) {
    std::mt19937 rng(7);
    for (int trial = 0; trial < 40; ++trial) {
        const int n = 1 + static_cast<int>(rng() % 300);
        // Sparse successor lists with cycles, self-loops, repeats and indices outside the graph (dropped).
        std::vector<std::vector<int32_t>> succ(static_cast<size_t>(n));
        for (auto& s : succ) {
            const int k = static_cast<int>(rng() % 4);
            for (int j = 0; j < k; ++j) s.push_back(static_cast<int32_t>(rng() % (n + 3)) - 1);
        }
        const hm::LaneDigraph g = hm::lane_digraph(succ);
        ASSERT_EQ(g.lanes(), static_cast<size_t>(n));
        const size_t sets = 1 + rng() % 64;
        std::vector<std::vector<int32_t>> seeds(sets);
        for (auto& s : seeds)
            for (int j = 0, k = static_cast<int>(rng() % 3) + (trial % 2); j < k; ++j)
                s.push_back(static_cast<int32_t>(rng() % (n + 2)) - 1);
        for (const hm::SeedMode mode : {hm::SeedMode::kSeedsReached, hm::SeedMode::kAfterOneStep}) {
            std::vector<uint64_t> masks;
            hm::reach_masks(g, seeds, mode, masks);
            ASSERT_EQ(masks.size(), static_cast<size_t>(n));
            for (size_t k = 0; k < sets; ++k) {
                const std::vector<char> want = reach_one(succ, seeds[k], mode);
                for (int l = 0; l < n; ++l)
                    ASSERT_EQ(((masks[static_cast<size_t>(l)] >> k) & 1) != 0, want[static_cast<size_t>(l)] != 0)
                        << "trial " << trial << " set " << k << " lane " << l << " mode " << static_cast<int>(mode);
            }
        }
    }
}

TEST(ReachMasks, ASeedIsReachedAfterOneStepOnlyOnACycle) {
    // 0 -> 1 -> 2 -> 1, 3 alone.
    const std::vector<std::vector<int32_t>> succ{{1}, {2}, {1}, {}};
    const hm::LaneDigraph g = hm::lane_digraph(succ);
    std::vector<uint64_t> m;
    const std::vector<std::vector<int32_t>> seeds{{0}, {1}, {3}};
    hm::reach_masks(g, seeds, hm::SeedMode::kAfterOneStep, m);
    EXPECT_EQ(m, (std::vector<uint64_t>{0b000, 0b011, 0b011, 0b000}));
    hm::reach_masks(g, seeds, hm::SeedMode::kSeedsReached, m);
    EXPECT_EQ(m, (std::vector<uint64_t>{0b001, 0b011, 0b011, 0b100}));
}

TEST(ReachMasks, ReadsAMapsSuccessorsAndRefusesMoreThan64Sets) {
    hm::Map map;
    map.lanes.resize(3);
    map.lanes[0].successors = {1, 7};  // 7 is not a lane
    map.lanes[1].successors = {2};
    const hm::LaneDigraph g = hm::lane_digraph(map);
    EXPECT_EQ(g.to, (std::vector<int32_t>{1, 2}));
    std::vector<uint64_t> m;
    hm::reach_masks(g, std::vector<std::vector<int32_t>>{{0}}, hm::SeedMode::kSeedsReached, m);
    EXPECT_EQ(m, (std::vector<uint64_t>{1, 1, 1}));
    EXPECT_THROW(hm::reach_masks(g, std::vector<std::vector<int32_t>>(65), hm::SeedMode::kSeedsReached, m),
                 std::invalid_argument);
}
