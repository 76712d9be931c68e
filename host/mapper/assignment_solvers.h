#pragma once
// Internal to assignment.cpp: the per-component solvers, both exact.
#include <cstdint>
#include <vector>

namespace host::mapper::detail {

// One connected component in local indices: rows [0, n_rows), cols [0, n_cols), edges as CSR over rows.
struct Component {
    int32_t n_rows = 0;
    int32_t n_cols = 0;
    std::vector<int32_t> row_begin;  // n_rows + 1
    std::vector<int32_t> col;        // per edge
    std::vector<double> weight;      // per edge, > 0
};

// Maximum-weight matching of the component; returns the local column of each row, or -1 for unmatched.
std::vector<int32_t> solve_dense(const Component& c);
std::vector<int32_t> solve_sparse(const Component& c);

}  // namespace host::mapper::detail
