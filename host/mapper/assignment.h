#pragma once
// Maximum-weight bipartite assignment where a zero weight means "not matched": the map merger's
// argmax_P Trace(P w) of the paper, with w(i, j) >= 0 and pairs of weight 0 dropped from the answer.
// The graph of nonzero weights is split into connected components (union-find) and each is solved exactly:
// dense shortest augmenting paths (Jonker-Volgenant / Crouse, as in scipy) on small components, a sparse
// variant (Dijkstra with potentials over the nonzero edges, one private "unmatched" column per row) on large
// ones. See docs/design/mapper.md "Assignment".
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace host::mapper {

struct WeightedPair {
    int32_t row = 0;
    int32_t col = 0;
    double weight = 0.0;
};

enum class AssignmentSolver { automatic, dense, sparse };

struct AssignmentOptions {
    AssignmentSolver solver = AssignmentSolver::automatic;
    // automatic: a component with rows * cols <= dense_max_cells and at least dense_min_density of its cells
    // nonzero is solved dense, any other sparse.
    int64_t dense_max_cells = 256 * 256;
    double dense_min_density = 0.2;
};

struct AssignmentResult {
    std::vector<WeightedPair> pairs;  // the matched pairs, every weight > 0, sorted by row
    double total_weight = 0.0;
};

// entries: (row, col, weight) triplets with 0 <= row < rows, 0 <= col < cols and a finite weight. Duplicate
// (row, col) entries are summed; pairs whose weight is then <= 0 are never matched (being unmatched scores 0).
// Throws host::mapper::Error on an index out of range or a non-finite weight.
AssignmentResult max_weight_assignment(int32_t rows, int32_t cols, std::span<const WeightedPair> entries,
                                       const AssignmentOptions& options = {});
// The same for a dense matrix of weights (zeros are absent pairs).
AssignmentResult max_weight_assignment(const Eigen::MatrixXd& weights, const AssignmentOptions& options = {});

namespace detail {
// Minimum-cost assignment of every row of a dense rows x cols cost matrix (row-major, rows <= cols, finite
// costs): returns the column of each row. Crouse's shortest augmenting path form of Jonker-Volgenant.
std::vector<int32_t> dense_min_cost_rows(const std::vector<double>& cost, int32_t rows, int32_t cols);
}  // namespace detail

}  // namespace host::mapper
