// The sparse solver: successive shortest augmenting paths on the nonzero edges only.
// Costs are -w. Every row i also owns a private column n_cols + i of cost 0 ("unmatched"), so every row can
// always be assigned and the best row-complete assignment is the best partial matching. Duals and a first
// matching come from an augmenting row reduction (below); then each row still free is assigned along a
// shortest augmenting path (Dijkstra with a binary heap over the nonzero edges). v <= 0 everywhere and v = 0 on
// every column that is still free, which with dual feasibility and tight matched edges is the optimality
// condition of a rectangular assignment (each row once, each column at most once); each Dijkstra touches only
// the columns it reaches.
#include <algorithm>
#include <limits>

#include "host/mapper/assignment_solvers.h"

namespace host::mapper::detail {
namespace {

// Jonker and Volgenant's augmenting row reduction (LAPJV's second phase), on the nonzero edges and the private
// columns: a free row takes the column of its lowest reduced cost c - v and lowers that column's v until it
// ties with the row's second best, evicting the previous holder, which is processed next. Most rows end up
// assigned without a shortest-path search. v only decreases, and only on columns being assigned, so v stays 0 on
// free columns and every assigned row keeps its column at the minimum of its reduced costs; free rows get
// u = that minimum. Those are the invariants the shortest-path phase needs (header comment). Bounded:
// three passes and at most 8 steps per row (more changed nothing measurable on the benchmark); whatever is left
// goes to the shortest paths.
void augmenting_row_reduction(const Component& c, std::vector<double>& u, std::vector<double>& v,
                              std::vector<int32_t>& col4row, std::vector<int32_t>& row4col) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const size_t nr = static_cast<size_t>(c.n_rows);
    const auto private_col = [&](size_t i) { return static_cast<size_t>(c.n_cols) + i; };
    // The two lowest reduced costs of row i and their columns.
    const auto two_best = [&](size_t i, double& u1, size_t& j1, double& u2, size_t& j2) {
        u1 = -v[private_col(i)];
        j1 = private_col(i);
        u2 = kInf;
        j2 = j1;
        for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e) {
            const size_t j = static_cast<size_t>(c.col[e]);
            const double h = -c.weight[e] - v[j];
            if (h < u1) {
                u2 = u1, j2 = j1;
                u1 = h, j1 = j;
            } else if (h < u2) {
                u2 = h, j2 = j;
            }
        }
    };
    std::vector<int32_t> free_rows(nr);
    for (size_t i = 0; i < nr; ++i) free_rows[i] = static_cast<int32_t>(i);
    size_t budget = 8 * nr;
    for (int pass = 0; pass < 3 && !free_rows.empty(); ++pass) {
        std::vector<int32_t> next;
        size_t k = 0;
        while (k < free_rows.size()) {
            const size_t i = static_cast<size_t>(free_rows[k++]);
            if (budget == 0) {
                next.push_back(static_cast<int32_t>(i));
                continue;
            }
            --budget;
            double u1, u2;
            size_t j1, j2;
            two_best(i, u1, j1, u2, j2);
            int32_t i0 = row4col[j1];
            const bool lowers = u2 < kInf && u1 < u2;
            if (lowers)
                v[j1] -= u2 - u1;
            else if (i0 >= 0 && j2 != j1) {  // a tie: take the second column if the first is held
                j1 = j2;
                i0 = row4col[j2];
            }
            if (i0 >= 0) col4row[static_cast<size_t>(i0)] = -1;
            row4col[j1] = static_cast<int32_t>(i);
            col4row[i] = static_cast<int32_t>(j1);
            if (i0 >= 0) {
                if (lowers)
                    free_rows[--k] = i0;  // its column got dearer by a positive step: try it again now
                else
                    next.push_back(i0);
            }
        }
        free_rows = std::move(next);
    }
    for (size_t i = 0; i < nr; ++i) {
        if (col4row[i] >= 0) {
            const size_t j = static_cast<size_t>(col4row[i]);
            double cost = 0.0;  // the private column's
            for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e)
                if (static_cast<size_t>(c.col[e]) == j) cost = -c.weight[e];
            u[i] = cost - v[j];
        } else {
            double u1, u2;
            size_t j1, j2;
            two_best(i, u1, j1, u2, j2);
            u[i] = u1;
        }
    }
}

// A 4-ary min-heap of column indices keyed by dist[j] (ties: smaller j first), with decrease-key: each column is
// in it at most once, so a search costs pushes per column reached, not per relaxation (the lazy binary heap it
// replaced held every improvement).
class ColumnHeap {
public:
    ColumnHeap(const std::vector<double>& key, size_t n) : key_(key), pos_(n, -1) {}
    void push_or_decrease(int32_t j) {
        int32_t p = pos_[static_cast<size_t>(j)];
        if (p < 0) {
            p = static_cast<int32_t>(heap_.size());
            heap_.push_back(j);
        }
        up(static_cast<size_t>(p), j);
    }
    int32_t pop() {  // the heap is not empty
        const int32_t top = heap_.front();
        pos_[static_cast<size_t>(top)] = -1;
        const int32_t last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty()) down(0, last);
        return top;
    }
    void clear() {
        for (const int32_t j : heap_) pos_[static_cast<size_t>(j)] = -1;
        heap_.clear();
    }

private:
    bool less(int32_t a, int32_t b) const {
        const double ka = key_[static_cast<size_t>(a)], kb = key_[static_cast<size_t>(b)];
        return ka < kb || (ka == kb && a < b);
    }
    void place(size_t k, int32_t j) {
        heap_[k] = j;
        pos_[static_cast<size_t>(j)] = static_cast<int32_t>(k);
    }
    void up(size_t k, int32_t j) {
        while (k > 0) {
            const size_t parent = (k - 1) / 4;
            if (!less(j, heap_[parent])) break;
            place(k, heap_[parent]);
            k = parent;
        }
        place(k, j);
    }
    void down(size_t k, int32_t j) {
        const size_t n = heap_.size();
        for (;;) {
            const size_t first = 4 * k + 1;
            if (first >= n) break;
            size_t best = first;
            for (size_t c = first + 1; c < std::min(n, first + 4); ++c)
                if (less(heap_[c], heap_[best])) best = c;
            if (!less(heap_[best], j)) break;
            place(k, heap_[best]);
            k = best;
        }
        place(k, j);
    }

    const std::vector<double>& key_;
    std::vector<int32_t> pos_;
    std::vector<int32_t> heap_;
};

}  // namespace

std::vector<int32_t> solve_sparse(const Component& c) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const size_t nr = static_cast<size_t>(c.n_rows);
    const size_t nc = static_cast<size_t>(c.n_cols) + nr;  // real columns, then one private column per row
    std::vector<double> u(nr), v(nc, 0.0), dist(nc, kInf);
    std::vector<int32_t> col4row(nr, -1), row4col(nc, -1), pred(nc, -1);
    std::vector<uint8_t> settled(nc, 0);

    augmenting_row_reduction(c, u, v, col4row, row4col);

    ColumnHeap heap(dist, nc);
    std::vector<int32_t> touched, scanned_rows, settled_cols;
    for (size_t s = 0; s < nr; ++s) {
        if (col4row[s] >= 0) continue;
        size_t i = s;
        double offset = 0.0, min_val = 0.0;
        // The nearest free column seen so far: the search ends there at the latest, so a column farther away
        // can never be settled before it and is not queued (every scanned row's private column is free unless
        // the row holds it, so this bound is found at once and prunes most of the heap).
        double bound = kInf;
        int32_t sink = -1;
        while (sink < 0) {
            scanned_rows.push_back(static_cast<int32_t>(i));
            const auto relax = [&](size_t j, double cost) {
                if (settled[j]) return;
                const double r = offset + cost - u[i] - v[j];
                if (r < dist[j] && r <= bound) {
                    if (dist[j] == kInf) touched.push_back(static_cast<int32_t>(j));
                    dist[j] = r;
                    pred[j] = static_cast<int32_t>(i);
                    heap.push_or_decrease(static_cast<int32_t>(j));
                    if (row4col[j] < 0) bound = r;
                }
            };
            relax(static_cast<size_t>(c.n_cols) + i, 0.0);
            for (int32_t e = c.row_begin[i]; e < c.row_begin[i + 1]; ++e)
                relax(static_cast<size_t>(c.col[e]), -c.weight[e]);
            // The private column of row s is always reachable, so the heap never runs dry before a sink.
            const int32_t j = heap.pop();
            const double d = dist[static_cast<size_t>(j)];
            settled[static_cast<size_t>(j)] = 1;
            settled_cols.push_back(j);
            if (row4col[static_cast<size_t>(j)] < 0) {
                sink = j;
                min_val = d;
            } else {
                i = static_cast<size_t>(row4col[static_cast<size_t>(j)]);
                offset = d;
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
        heap.clear();
    }
    for (int32_t& j : col4row)
        if (j >= c.n_cols) j = -1;
    return col4row;
}

}  // namespace host::mapper::detail
