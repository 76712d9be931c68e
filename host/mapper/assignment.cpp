// Component splitting and the dense solver of max_weight_assignment.
#include "host/mapper/assignment.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "host/mapper/assignment_solvers.h"
#include "host/mapper/error.h"
#include "host/mapper/union_find.h"

namespace host::mapper {
namespace detail {

std::vector<int32_t> dense_min_cost_rows(const std::vector<double>& cost, int32_t rows, int32_t cols) {
    if (rows > cols)
        throw Error("dense_min_cost_rows: rows " + std::to_string(rows) + " > cols " + std::to_string(cols));
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const size_t nr = static_cast<size_t>(rows), nc = static_cast<size_t>(cols);
    std::vector<double> u(nr, 0.0), v(nc, 0.0), dist(nc);
    std::vector<int32_t> path(nc, -1), col4row(nr, -1), row4col(nc, -1), remaining(nc);
    std::vector<uint8_t> row_seen(nr), col_seen(nc);
    for (size_t cur = 0; cur < nr; ++cur) {
        // Dijkstra over columns in reduced costs from row cur, to the first free column.
        std::fill(row_seen.begin(), row_seen.end(), uint8_t{0});
        std::fill(col_seen.begin(), col_seen.end(), uint8_t{0});
        std::fill(dist.begin(), dist.end(), kInf);
        for (size_t k = 0; k < nc; ++k) remaining[k] = static_cast<int32_t>(nc - 1 - k);
        size_t n_remaining = nc;
        double min_val = 0.0;
        size_t i = cur;
        int32_t sink = -1;
        while (sink < 0) {
            row_seen[i] = 1;
            size_t best = 0;
            double lowest = kInf;
            const double* ci = &cost[i * nc];
            for (size_t k = 0; k < n_remaining; ++k) {
                const size_t j = static_cast<size_t>(remaining[k]);
                const double r = min_val + ci[j] - u[i] - v[j];
                if (r < dist[j]) {
                    path[j] = static_cast<int32_t>(i);
                    dist[j] = r;
                }
                // Among equal distances prefer a free column: the search can stop there.
                if (dist[j] < lowest || (dist[j] == lowest && row4col[j] < 0)) {
                    lowest = dist[j];
                    best = k;
                }
            }
            min_val = lowest;
            const size_t j = static_cast<size_t>(remaining[best]);
            if (row4col[j] < 0)
                sink = static_cast<int32_t>(j);
            else
                i = static_cast<size_t>(row4col[j]);
            col_seen[j] = 1;
            remaining[best] = remaining[--n_remaining];
        }
        u[cur] += min_val;
        for (size_t r = 0; r < nr; ++r)
            if (row_seen[r] && r != cur) u[r] += min_val - dist[static_cast<size_t>(col4row[r])];
        for (size_t j = 0; j < nc; ++j)
            if (col_seen[j]) v[j] -= min_val - dist[j];
        for (int32_t j = sink;;) {
            const int32_t r = path[static_cast<size_t>(j)];
            row4col[static_cast<size_t>(j)] = r;
            std::swap(col4row[static_cast<size_t>(r)], j);
            if (static_cast<size_t>(r) == cur) break;
        }
    }
    return col4row;
}

std::vector<int32_t> solve_dense(const Component& c) {
    // Cost -w with absent pairs 0: with nonnegative weights, a full assignment of the smaller side on this
    // padded matrix has the value of the best partial matching (a pair of weight 0 is "unmatched").
    const bool transpose = c.n_rows > c.n_cols;
    const int32_t nr = transpose ? c.n_cols : c.n_rows, nc = transpose ? c.n_rows : c.n_cols;
    std::vector<double> cost(static_cast<size_t>(nr) * static_cast<size_t>(nc), 0.0);
    for (int32_t r = 0; r < c.n_rows; ++r)
        for (int32_t e = c.row_begin[r]; e < c.row_begin[r + 1]; ++e) {
            const size_t a = static_cast<size_t>(transpose ? c.col[e] : r);
            const size_t b = static_cast<size_t>(transpose ? r : c.col[e]);
            cost[a * static_cast<size_t>(nc) + b] = -c.weight[e];
        }
    const std::vector<int32_t> match = dense_min_cost_rows(cost, nr, nc);
    std::vector<int32_t> col_of_row(static_cast<size_t>(c.n_rows), -1);
    for (int32_t a = 0; a < nr; ++a) {
        const int32_t b = match[static_cast<size_t>(a)];
        const int32_t r = transpose ? b : a, col = transpose ? a : b;
        if (cost[static_cast<size_t>(a) * static_cast<size_t>(nc) + static_cast<size_t>(b)] < 0.0)
            col_of_row[static_cast<size_t>(r)] = col;
    }
    return col_of_row;
}

}  // namespace detail

namespace {

// Sorted, duplicate-summed, positive entries; throws on bad indices or weights.
std::vector<WeightedPair> clean_entries(int32_t rows, int32_t cols, std::span<const WeightedPair> entries) {
    if (rows < 0 || cols < 0)
        throw Error("max_weight_assignment: negative size " + std::to_string(rows) + " x " + std::to_string(cols));
    std::vector<WeightedPair> e(entries.begin(), entries.end());
    for (const WeightedPair& p : e) {
        if (p.row < 0 || p.row >= rows || p.col < 0 || p.col >= cols)
            throw Error("max_weight_assignment: entry (" + std::to_string(p.row) + ", " + std::to_string(p.col) +
                        ") outside " + std::to_string(rows) + " x " + std::to_string(cols));
        if (!std::isfinite(p.weight))
            throw Error("max_weight_assignment: weight of (" + std::to_string(p.row) + ", " + std::to_string(p.col) +
                        ") is not finite");
    }
    // Rows by a counting sort (stable, O(n + rows)), then columns within each row, where a row already in order
    // (a dense matrix read row by row, the mapper's cluster x group pairs) costs one pass.
    {
        std::vector<size_t> start(static_cast<size_t>(rows) + 1, 0);
        for (const WeightedPair& p : e) ++start[static_cast<size_t>(p.row) + 1];
        for (size_t r = 0; r < static_cast<size_t>(rows); ++r) start[r + 1] += start[r];
        std::vector<WeightedPair> by_row(e.size());
        std::vector<size_t> next(start.begin(), start.end() - 1);
        for (const WeightedPair& p : e) by_row[next[static_cast<size_t>(p.row)]++] = p;
        const auto by_col = [](const WeightedPair& a, const WeightedPair& b) { return a.col < b.col; };
        for (size_t r = 0; r < static_cast<size_t>(rows); ++r) {
            const auto first = by_row.begin() + static_cast<std::ptrdiff_t>(start[r]);
            const auto last = by_row.begin() + static_cast<std::ptrdiff_t>(start[r + 1]);
            if (!std::is_sorted(first, last, by_col)) std::stable_sort(first, last, by_col);
        }
        e = std::move(by_row);
    }
    size_t w = 0;
    for (size_t k = 0; k < e.size(); ++k) {
        if (w > 0 && e[w - 1].row == e[k].row && e[w - 1].col == e[k].col)
            e[w - 1].weight += e[k].weight;
        else
            e[w++] = e[k];
    }
    e.resize(w);
    std::erase_if(e, [](const WeightedPair& p) { return !(p.weight > 0.0); });
    return e;
}

bool use_dense(const detail::Component& c, const AssignmentOptions& o) {
    if (o.solver != AssignmentSolver::automatic) return o.solver == AssignmentSolver::dense;
    const int64_t cells = int64_t{c.n_rows} * c.n_cols;
    return cells <= o.dense_max_cells && static_cast<double>(c.col.size()) >= o.dense_min_density * cells;
}

}  // namespace

AssignmentResult max_weight_assignment(int32_t rows, int32_t cols, std::span<const WeightedPair> entries,
                                       const AssignmentOptions& options) {
    const std::vector<WeightedPair> e = clean_entries(rows, cols, entries);
    AssignmentResult out;
    if (e.empty()) return out;
    // Components over rows [0, rows) and columns [rows, rows + cols).
    UnionFind uf(static_cast<size_t>(rows) + static_cast<size_t>(cols));
    for (const WeightedPair& p : e) uf.unite(static_cast<uint32_t>(p.row), static_cast<uint32_t>(rows + p.col));
    // Local indices: nodes numbered in order of appearance within their component.
    std::vector<int32_t> comp_of_root(uf.size(), -1), local(uf.size(), -1);
    std::vector<detail::Component> comps;
    std::vector<std::vector<int32_t>> row_ids, col_ids;  // local -> global
    const auto comp_of = [&](uint32_t node) {
        const uint32_t r = uf.find(node);
        if (comp_of_root[r] < 0) {
            comp_of_root[r] = static_cast<int32_t>(comps.size());
            comps.emplace_back();
            row_ids.emplace_back();
            col_ids.emplace_back();
        }
        return comp_of_root[r];
    };
    for (const WeightedPair& p : e) {  // rows ascending, so each component's CSR is built in order
        const int32_t k = comp_of(static_cast<uint32_t>(p.row));
        detail::Component& c = comps[static_cast<size_t>(k)];
        if (local[static_cast<size_t>(p.row)] < 0) {
            local[static_cast<size_t>(p.row)] = c.n_rows++;
            row_ids[static_cast<size_t>(k)].push_back(p.row);
            c.row_begin.push_back(static_cast<int32_t>(c.col.size()));
        }
        const size_t col_node = static_cast<size_t>(rows) + static_cast<size_t>(p.col);
        if (local[col_node] < 0) {
            local[col_node] = c.n_cols++;
            col_ids[static_cast<size_t>(k)].push_back(p.col);
        }
        c.col.push_back(local[col_node]);
        c.weight.push_back(p.weight);
    }
    for (size_t k = 0; k < comps.size(); ++k) {
        detail::Component& c = comps[k];
        c.row_begin.push_back(static_cast<int32_t>(c.col.size()));
        std::vector<int32_t> match;
        if (c.n_rows == 1 || c.n_cols == 1) {
            // A star: the heaviest edge.
            const size_t best =
                static_cast<size_t>(std::max_element(c.weight.begin(), c.weight.end()) - c.weight.begin());
            match.assign(static_cast<size_t>(c.n_rows), -1);
            int32_t r = 0;
            while (c.row_begin[static_cast<size_t>(r) + 1] <= static_cast<int32_t>(best)) ++r;
            match[static_cast<size_t>(r)] = c.col[best];
        } else {
            match = use_dense(c, options) ? detail::solve_dense(c) : detail::solve_sparse(c);
        }
        for (int32_t r = 0; r < c.n_rows; ++r) {
            const int32_t lc = match[static_cast<size_t>(r)];
            if (lc < 0) continue;
            for (int32_t q = c.row_begin[r]; q < c.row_begin[r + 1]; ++q)
                if (c.col[q] == lc) {
                    out.pairs.push_back({row_ids[k][static_cast<size_t>(r)], col_ids[k][static_cast<size_t>(lc)],
                                         c.weight[static_cast<size_t>(q)]});
                    break;
                }
        }
    }
    std::sort(out.pairs.begin(), out.pairs.end(),
              [](const WeightedPair& a, const WeightedPair& b) { return a.row < b.row; });
    for (const WeightedPair& p : out.pairs) out.total_weight += p.weight;
    return out;
}

AssignmentResult max_weight_assignment(const Eigen::MatrixXd& weights, const AssignmentOptions& options) {
    std::vector<WeightedPair> e;
    // Column by column, the order of Eigen's storage; clean_entries' counting sort puts the rows in order.
    for (Eigen::Index c = 0; c < weights.cols(); ++c)
        for (Eigen::Index r = 0; r < weights.rows(); ++r)
            if (weights(r, c) != 0.0) e.push_back({static_cast<int32_t>(r), static_cast<int32_t>(c), weights(r, c)});
    return max_weight_assignment(static_cast<int32_t>(weights.rows()), static_cast<int32_t>(weights.cols()), e,
                                 options);
}

}  // namespace host::mapper
