#pragma once
// Helpers shared by the hdmap tests.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "host/hdmap/map.h"

namespace hdmap_test {

inline std::string hdmaps_dir() { return std::string(SIO_SHARED_DIR) + "/data/hdmaps"; }

// A scratch file path under the build's temporary directory.
inline std::string temp_path(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("sio_hdmap_test_" + name)).string();
}

inline double total_lane_length_m(const host::hdmap::Map& map) {
    // A lane's length: its centre line where the source has one, else the mean of its two sides.
    double total_m = 0.0;
    for (const auto& lane : map.lanes) {
        if (!lane.centerline_local.empty()) {
            total_m += host::hdmap::polyline_length_m(lane.centerline_local);
            continue;
        }
        double side_m[2] = {0.0, 0.0};
        int k = 0;
        for (const auto* side : {&lane.left, &lane.right}) {
            for (int b : *side) side_m[k] += map.boundaries[static_cast<std::size_t>(b)].length_m();
            ++k;
        }
        total_m += 0.5 * (side_m[0] + side_m[1]);
    }
    return total_m;
}

// Every boundary of a within tol_m of the boundary of b at the same index, same type and attributes.
inline void expect_same_boundaries(const host::hdmap::Map& a, const host::hdmap::Map& b, double tol_m) {
    ASSERT_EQ(a.boundaries.size(), b.boundaries.size());
    for (std::size_t i = 0; i < a.boundaries.size(); ++i) {
        const auto& x = a.boundaries[i];
        const auto& y = b.boundaries[i];
        ASSERT_EQ(x.points_local.size(), y.points_local.size()) << "boundary " << i;
        EXPECT_EQ(x.type, y.type) << "boundary " << i;
        EXPECT_EQ(x.road_id, y.road_id) << "boundary " << i;
        EXPECT_EQ(x.source_id, y.source_id) << "boundary " << i;
        EXPECT_NEAR(x.confidence, y.confidence, 1e-9) << "boundary " << i;
        double worst_m = 0.0;
        for (std::size_t k = 0; k < x.points_local.size(); ++k)
            worst_m = std::max(worst_m, (x.points_local[k] - y.points_local[k]).norm());
        EXPECT_LE(worst_m, tol_m) << "boundary " << i;
    }
}

}  // namespace hdmap_test
