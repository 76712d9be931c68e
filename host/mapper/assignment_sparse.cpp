// The sparse solver: successive shortest augmenting paths on the nonzero edges only.
// Costs are -w. Every row i also owns a private column n_cols + i of cost 0 ("unmatched"), so every row can
// always be assigned and the best row-complete assignment is the best partial matching. Duals start from a row
// reduction (u_i = -max_j w_ij, v = 0) with the rows' heaviest free edges matched greedily; v stays 0 on every
// column that is still free, which is the complementary slackness of a rectangular assignment, and each
// Dijkstra touches only the columns it reaches.
#include <algorithm>
#include <limits>
#include <queue>

#include "host/mapper/assignment_solvers.h"

namespace host::mapper::detail {

std::vector<int32_t> solve_sparse(const Component& c) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const size_t nr = static_cast<size_t>(c.n_rows);
    const size_t nc = static_cast<size_t>(c.n_cols) + nr;  // real columns, then one private column per row
    std::vector<double> u(nr), v(nc, 0.0), dist(nc, kInf);
    std::vector<int32_t> col4row(nr, -1), row4col(nc, -1), pred(nc, -1);
    std::vector<uint8_t> settled(nc, 0);

    for (size_t i = 0; i < nr; ++i) {
        double best = 0.0;
        for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e) best = std::max(best, c.weight[e]);
        u[i] = -best;
        for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e) {
            const size_t j = static_cast<size_t>(c.col[e]);
            if (c.weight[e] == best && row4col[j] < 0) {
                row4col[j] = static_cast<int32_t>(i);
                col4row[i] = static_cast<int32_t>(j);
                break;
            }
        }
    }

    using Item = std::pair<double, int32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    std::vector<int32_t> touched, scanned_rows, settled_cols;
    for (size_t s = 0; s < nr; ++s) {
        if (col4row[s] >= 0) continue;
        size_t i = s;
        double offset = 0.0, min_val = 0.0;
        int32_t sink = -1;
        while (sink < 0) {
            scanned_rows.push_back(static_cast<int32_t>(i));
            const auto relax = [&](size_t j, double cost) {
                if (settled[j]) return;
                const double r = offset + cost - u[i] - v[j];
                if (r < dist[j]) {
                    if (dist[j] == kInf) touched.push_back(static_cast<int32_t>(j));
                    dist[j] = r;
                    pred[j] = static_cast<int32_t>(i);
                    heap.emplace(r, static_cast<int32_t>(j));
                }
            };
            for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e)
                relax(static_cast<size_t>(c.col[e]), -c.weight[e]);
            relax(static_cast<size_t>(c.n_cols) + i, 0.0);
            // The private column of row s is always reachable, so the heap never runs dry before a sink.
            for (;;) {
                const auto [d, j] = heap.top();
                heap.pop();
                if (settled[static_cast<size_t>(j)] || d > dist[static_cast<size_t>(j)]) continue;
                settled[static_cast<size_t>(j)] = 1;
                settled_cols.push_back(j);
                if (row4col[static_cast<size_t>(j)] < 0) {
                    sink = j;
                    min_val = d;
                } else {
                    i = static_cast<size_t>(row4col[static_cast<size_t>(j)]);
                    offset = d;
                }
                break;
            }
        }
        u[s] += min_val;
        for (const int32_t r : scanned_rows)
            if (static_cast<size_t>(r) != s)
                u[static_cast<size_t>(r)] += min_val - dist[static_cast<size_t>(col4row[static_cast<size_t>(r)])];
        for (const int32_t j : settled_cols) v[static_cast<size_t>(j)] -= min_val - dist[static_cast<size_t>(j)];
        for (int32_t j = sink;;) {
            const int32_t r = pred[static_cast<size_t>(j)];
            row4col[static_cast<size_t>(j)] = r;
            std::swap(col4row[static_cast<size_t>(r)], j);
            if (static_cast<size_t>(r) == s) break;
        }
        for (const int32_t j : touched) {
            dist[static_cast<size_t>(j)] = kInf;
            settled[static_cast<size_t>(j)] = 0;
        }
        touched.clear();
        scanned_rows.clear();
        settled_cols.clear();
        heap = {};
    }
    for (int32_t& j : col4row)
        if (j >= c.n_cols) j = -1;
    return col4row;
}

}  // namespace host::mapper::detail
