// DBSCAN against scikit-learn on sets from the project's seeded generator (skipped when python or the
// baseline scripts are absent).
#include <gtest/gtest.h>

#include "host/mapper/dbscan.h"
#include "test_points.h"

namespace {

const std::string kBaselines = std::string(SIO_SHARED_DIR) + "/tools/baselines";

void compare_with_sklearn(size_t n) {
    if (!mapper_test::file_exists(kBaselines + "/gen_lanes.py") ||
        !mapper_test::file_exists(kBaselines + "/sklearn_dbscan.py"))
        GTEST_SKIP() << "needs ../shared/tools/baselines/{gen_lanes,sklearn_dbscan}.py: absent";
    if (!mapper_test::python_has("sklearn") || !mapper_test::python_has("numpy"))
        GTEST_SKIP() << "needs /usr/bin/python3 with numpy and sklearn: absent";
    mapper_test::TempDir dir("sio-dbscan");
    const std::string points = (dir.path() / ("lanes_" + std::to_string(n) + ".f64")).string();
    const std::string labels = (dir.path() / "labels.i32").string();
    // gen_lanes.py's command line writes all three sizes; importing it makes just the one needed.
    const std::string gen = "/usr/bin/python3 -c \"import sys; sys.path.insert(0, '" + kBaselines +
                            "'); import gen_lanes; gen_lanes.gen_lanes(" + std::to_string(n) + ").tofile('" + points +
                            "')\"";
    ASSERT_EQ(mapper_test::run_command(gen), 0) << gen;
    const std::string ref = "/usr/bin/python3 " + kBaselines + "/sklearn_dbscan.py " + points + " 0.5 6 1 " + labels;
    std::string json;
    ASSERT_EQ(mapper_test::run_command(ref, &json), 0) << ref;
    const std::vector<double> xy = mapper_test::read_binary<double>(points, 2 * n);
    const std::vector<int32_t> sk_labels = mapper_test::read_binary<int32_t>(labels, n);
    const std::vector<uint8_t> sk_core = mapper_test::read_binary<uint8_t>(labels, n, n * sizeof(int32_t));
    ASSERT_EQ(xy.size(), 2 * n);
    ASSERT_EQ(sk_labels.size(), n);
    ASSERT_EQ(sk_core.size(), n);

    const host::mapper::DbscanResult r = host::mapper::dbscan(xy.data(), n, 0.5, 6, 2);
    EXPECT_EQ(r.is_core, sk_core);
    EXPECT_EQ(r.n_clusters, *std::max_element(sk_labels.begin(), sk_labels.end()) + 1);
    size_t differ = 0;
    for (size_t i = 0; i < n; ++i) differ += r.labels[i] != sk_labels[i];
    // Same numbering and border rule as scikit-learn: label for label.
    EXPECT_EQ(differ, 0u) << "of " << n << " labels; sklearn: " << json;
}

}  // namespace

TEST(DbscanSklearn, GeneratedLanes1e4) { compare_with_sklearn(10000); }
TEST(DbscanSklearn, GeneratedLanes1e5) { compare_with_sklearn(100000); }
