#include "host/mapper/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

#include "host/mapper/error.h"
#include "test_points.h"

using host::mapper::AssignmentOptions;
using host::mapper::AssignmentResult;
using host::mapper::AssignmentSolver;
using host::mapper::max_weight_assignment;
using host::mapper::WeightedPair;

namespace {

// rows x cols weights, each cell nonzero with probability density; integer weights make ties likely.
Eigen::MatrixXd random_weights(int rows, int cols, double density, bool integer, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(rows, cols);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
            if (u(rng) < density) w(r, c) = integer ? std::floor(1 + 9 * u(rng)) : u(rng);
    return w;
}

// The best total over every injective map of the smaller side into the larger (zero pairs = unmatched).
double brute_force_best(const Eigen::MatrixXd& w) {
    const bool t = w.rows() > w.cols();
    const Eigen::MatrixXd m = t ? Eigen::MatrixXd(w.transpose()) : w;
    std::vector<int> cols(static_cast<size_t>(m.cols()));
    std::iota(cols.begin(), cols.end(), 0);
    double best = 0.0;
    do {
        double s = 0.0;
        for (Eigen::Index r = 0; r < m.rows(); ++r) s += m(r, cols[static_cast<size_t>(r)]);
        best = std::max(best, s);
    } while (std::next_permutation(cols.begin(), cols.end()));
    return best;
}

// A valid matching: each row and column at most once, weights those of the matrix and > 0, total their sum.
void expect_valid(const Eigen::MatrixXd& w, const AssignmentResult& r) {
    std::set<int32_t> rows, cols;
    double total = 0.0;
    for (const WeightedPair& p : r.pairs) {
        EXPECT_TRUE(rows.insert(p.row).second) << "row " << p.row << " twice";
        EXPECT_TRUE(cols.insert(p.col).second) << "col " << p.col << " twice";
        EXPECT_EQ(p.weight, w(p.row, p.col));
        EXPECT_GT(p.weight, 0.0);
        total += p.weight;
    }
    EXPECT_NEAR(total, r.total_weight, 1e-9 * std::max(1.0, total));
}

AssignmentOptions with(AssignmentSolver s) {
    AssignmentOptions o;
    o.solver = s;
    return o;
}

}  // namespace

TEST(Assignment, MatchesAllPermutationsUpToSeven) {
    std::mt19937 rng(42);
    for (int rows = 1; rows <= 7; ++rows)
        for (int cols = 1; cols <= 7; ++cols)
            for (int rep = 0; rep < 6; ++rep) {
                const Eigen::MatrixXd w = random_weights(rows, cols, rep % 3 == 0 ? 1.0 : 0.4, rep % 2 == 0, rng);
                const double best = brute_force_best(w);
                for (AssignmentSolver s :
                     {AssignmentSolver::automatic, AssignmentSolver::dense, AssignmentSolver::sparse}) {
                    const AssignmentResult r = max_weight_assignment(w, with(s));
                    expect_valid(w, r);
                    EXPECT_NEAR(r.total_weight, best, 1e-9)
                        << rows << "x" << cols << " rep " << rep << " solver " << static_cast<int>(s);
                }
            }
}

TEST(Assignment, SparseAgreesWithDenseOnMidSizes) {
    std::mt19937 rng(7);
    for (auto [rows, cols, density] : {std::tuple{40, 60, 0.1},
                                       {120, 80, 0.05},
                                       {200, 200, 0.02},
                                       {300, 250, 0.2},
                                       {97, 13, 0.5},
                                       {500, 500, 0.01}}) {
        for (bool integer : {false, true}) {
            const Eigen::MatrixXd w = random_weights(rows, cols, density, integer, rng);
            const AssignmentResult dense = max_weight_assignment(w, with(AssignmentSolver::dense));
            const AssignmentResult sparse = max_weight_assignment(w, with(AssignmentSolver::sparse));
            const AssignmentResult automatic = max_weight_assignment(w);
            expect_valid(w, dense);
            expect_valid(w, sparse);
            expect_valid(w, automatic);
            EXPECT_NEAR(sparse.total_weight, dense.total_weight, 1e-9 * dense.total_weight) << rows << "x" << cols;
            EXPECT_NEAR(automatic.total_weight, dense.total_weight, 1e-9 * dense.total_weight) << rows << "x" << cols;
        }
    }
}

TEST(Assignment, DenseSolverAloneMatchesPermutations) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-5.0, 5.0);
    for (int rows = 1; rows <= 6; ++rows)
        for (int cols = rows; cols <= 7; ++cols) {
            std::vector<double> cost(static_cast<size_t>(rows * cols));
            for (double& c : cost) c = u(rng);
            const std::vector<int32_t> m = host::mapper::detail::dense_min_cost_rows(cost, rows, cols);
            double got = 0.0;
            for (int r = 0; r < rows; ++r) got += cost[static_cast<size_t>(r * cols + m[static_cast<size_t>(r)])];
            std::vector<int> p(static_cast<size_t>(cols));
            std::iota(p.begin(), p.end(), 0);
            double best = 1e300;
            do {
                double s = 0.0;
                for (int r = 0; r < rows; ++r) s += cost[static_cast<size_t>(r * cols + p[static_cast<size_t>(r)])];
                best = std::min(best, s);
            } while (std::next_permutation(p.begin(), p.end()));
            EXPECT_NEAR(got, best, 1e-9) << rows << "x" << cols;
        }
}

TEST(Assignment, TripletsSumDuplicatesAndDropNonPositive) {
    const std::vector<WeightedPair> e = {{0, 0, 2.0}, {0, 0, 3.0}, {0, 1, 4.0}, {1, 1, -1.0}, {1, 0, 0.0}, {2, 2, 1.0}};
    const AssignmentResult r = max_weight_assignment(3, 3, e);
    ASSERT_EQ(r.pairs.size(), 2u);
    EXPECT_EQ(r.pairs[0].row, 0);
    EXPECT_EQ(r.pairs[0].col, 0);
    EXPECT_EQ(r.pairs[0].weight, 5.0);
    EXPECT_EQ(r.pairs[1].row, 2);
    EXPECT_EQ(r.total_weight, 6.0);
}

TEST(Assignment, EmptyAndInvalid) {
    EXPECT_TRUE(max_weight_assignment(0, 0, std::vector<WeightedPair>{}).pairs.empty());
    EXPECT_TRUE(max_weight_assignment(Eigen::MatrixXd::Zero(4, 3)).pairs.empty());
    EXPECT_THROW(max_weight_assignment(2, 2, std::vector<WeightedPair>{{2, 0, 1.0}}), host::mapper::Error);
    EXPECT_THROW(max_weight_assignment(2, 2, std::vector<WeightedPair>{{0, -1, 1.0}}), host::mapper::Error);
    EXPECT_THROW(max_weight_assignment(2, 2, std::vector<WeightedPair>{{0, 0, std::nan("")}}), host::mapper::Error);
    EXPECT_THROW(max_weight_assignment(-1, 2, std::vector<WeightedPair>{}), host::mapper::Error);
}

TEST(Assignment, ManySmallComponents) {
    // Block-diagonal: 300 independent 3x4 blocks; the optimum is the sum of the blocks' optima.
    std::mt19937 rng(9);
    std::vector<WeightedPair> e;
    double expected = 0.0;
    for (int b = 0; b < 300; ++b) {
        const Eigen::MatrixXd w = random_weights(3, 4, 0.7, true, rng);
        expected += brute_force_best(w);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                if (w(r, c) > 0) e.push_back({3 * b + r, 4 * b + c, w(r, c)});
    }
    EXPECT_NEAR(max_weight_assignment(900, 1200, e).total_weight, expected, 1e-9);
}

TEST(AssignmentScipy, SameObjectiveAsLinearSumAssignment) {
    const std::string script = std::string(SIO_SHARED_DIR) + "/tools/baselines/scipy_lsa.py";
    if (!mapper_test::file_exists(script)) GTEST_SKIP() << "needs ../shared/tools/baselines/scipy_lsa.py: absent";
    if (!mapper_test::python_has("scipy")) GTEST_SKIP() << "needs /usr/bin/python3 with scipy: absent";
    mapper_test::TempDir dir("sio-lsa");
    std::mt19937 rng(5);
    for (auto [rows, cols, density] : {std::tuple{150, 150, 0.05}, {90, 160, 0.1}, {200, 70, 0.3}}) {
        const Eigen::MatrixXd w = random_weights(rows, cols, density, true, rng);
        const std::string path = (dir.path() / "w.f64").string();
        {
            const Eigen::Matrix<double, -1, -1, Eigen::RowMajor> rm = w;
            std::ofstream f(path, std::ios::binary);
            f.write(reinterpret_cast<const char*>(rm.data()), static_cast<std::streamsize>(rm.size() * sizeof(double)));
        }
        std::string json;
        const std::string cmd = "/usr/bin/python3 " + script + " " + path + " " + std::to_string(rows) + " " +
                                std::to_string(cols) + " maximize 1";
        ASSERT_EQ(mapper_test::run_command(cmd, &json), 0) << cmd;
        const size_t at = json.find("\"objective\": ");
        ASSERT_NE(at, std::string::npos) << json;
        const double scipy_objective = std::stod(json.substr(at + 13));
        EXPECT_NEAR(max_weight_assignment(w).total_weight, scipy_objective, 1e-9 * scipy_objective) << json;
    }
}
