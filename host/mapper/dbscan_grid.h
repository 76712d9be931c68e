#pragma once
// Internal to dbscan.cpp: the points sorted into square cells of side just under eps / sqrt(2), so that any two
// points of one cell are neighbours, and every neighbour of a point lies in the 5 x 5 block of cells around its
// own. Cells are ordered by (row, column); each row of cells is a contiguous run, so the cells around a cell are
// found by walking five sorted runs with a pointer each, without a hash table.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "host/mapper/buffer.h"

namespace host::mapper::detail {

// Points readable past the last one in Grid::xy (zeros): a gather may copy this many points of a cell whatever
// its size, which keeps its loop free of data-dependent branches.
constexpr size_t kGatherPad = 4;

struct Grid {
    Buffer<double> xy;            // 2 (n + kGatherPad), interleaved, in cell order; the pad is zeros
    Buffer<uint32_t> perm;        // cell-order position -> input index
    Buffer<uint32_t> cell_begin;  // n_cells + 1 offsets into xy / perm
    Buffer<int64_t> cell_col;     // column of each cell
    Buffer<uint32_t> row_begin;   // n_rows + 1 offsets into the cells
    Buffer<int64_t> row_index;    // row of each run of cells
    // A point's cell is floor((p - origin) * inv_side); reach_units2 bounds (eps / side)^2 and slack_units the
    // rounding of that map, both in cell units, for the point-to-cell distance test of cell_out_of_reach().
    double x0 = 0.0, y0 = 0.0, inv_side = 1.0, reach_units2 = 0.0, slack_units = 0.0;

    size_t n_cells() const { return cell_col.size(); }
    size_t n_rows() const { return row_index.size(); }
};

// Sorts the points into the grid. Checks the input (finite coordinates, eps resolvable) and throws Error.
Grid build_grid(const double* xy, size_t n, double eps_m, int threads);

// Where a point lies in cell units relative to the corner of its own cell (row, col): in [0, 1) up to rounding.
inline void cell_units(const Grid& g, const double* p, int64_t row, int64_t col, double& ux, double& uy) {
    ux = (p[0] - g.x0) * g.inv_side - static_cast<double>(col);
    uy = (p[1] - g.y0) * g.inv_side - static_cast<double>(row);
}

// True when no point of the cell at offset (drow, dcol) from a point's cell can be within eps of the point
// (ux, uy in cell units): the gap to that cell's square exceeds eps with a margin for rounding.
inline bool cell_out_of_reach(const Grid& g, double ux, double uy, int drow, int dcol) {
    const double gx = dcol > 0 ? dcol - ux : dcol < 0 ? ux - (dcol + 1) : 0.0;
    const double gy = drow > 0 ? drow - uy : drow < 0 ? uy - (drow + 1) : 0.0;
    const double ax = std::max(gx - g.slack_units, 0.0), ay = std::max(gy - g.slack_units, 0.0);
    return ax * ax + ay * ay > g.reach_units2;
}

// The non-empty cells whose row and column differ from a cell's own by at most 2 (the cell itself included), in
// cell order, with their offsets.
struct Neighbourhood {
    uint32_t cell = 0;
    int64_t row = 0, col = 0;
    int count = 0;
    uint32_t nb[25];
    int8_t drow[25], dcol[25];
};

// Calls visit(h) for each cell in [cell_lo, cell_hi) for which need(cell) holds. Each neighbour row is walked
// with a pointer that only moves forward, so a block of cells costs O(its cells + their neighbours).
// kForward: only the neighbours after the cell in cell order (for symmetric pair work).
template <bool kForward = false, class Need, class Visit>
void for_each_neighbourhood(const Grid& g, uint32_t cell_lo, uint32_t cell_hi, Need&& need, Visit&& visit) {
    if (cell_lo >= cell_hi) return;
    Neighbourhood h;
    uint32_t ptr[5], end[5];
    int8_t row_off[5];
    int n_nb_rows = 0;
    size_t row =
        static_cast<size_t>(std::upper_bound(g.row_begin.begin(), g.row_begin.end(), cell_lo) - g.row_begin.begin()) -
        1;
    bool row_changed = true;
    for (uint32_t c = cell_lo; c < cell_hi; ++c) {
        while (c >= g.row_begin[row + 1]) {
            ++row;
            row_changed = true;
        }
        if (!need(c)) continue;
        const int64_t col = g.cell_col[c];
        if (row_changed) {
            // Rows are distinct and sorted, so rows within +-2 of this one are within 2 runs of it.
            n_nb_rows = 0;
            const size_t q_lo = row >= 2 ? row - 2 : 0, q_hi = std::min(g.n_rows(), row + 3);
            for (size_t q = q_lo; q < q_hi; ++q) {
                const int64_t d = g.row_index[q] - g.row_index[row];
                if (d < (kForward ? 0 : -2) || d > 2) continue;
                const int64_t* first = g.cell_col.begin() + g.row_begin[q];
                const int64_t* last = g.cell_col.begin() + g.row_begin[q + 1];
                ptr[n_nb_rows] = static_cast<uint32_t>(std::lower_bound(first, last, col - 2) - g.cell_col.begin());
                end[n_nb_rows] = g.row_begin[q + 1];
                row_off[n_nb_rows] = static_cast<int8_t>(d);
                ++n_nb_rows;
            }
            row_changed = false;
        }
        h.cell = c;
        h.row = g.row_index[row];
        h.col = col;
        h.count = 0;
        for (int k = 0; k < n_nb_rows; ++k) {
            const int64_t from = kForward && row_off[k] == 0 ? col + 1 : col - 2;
            while (ptr[k] < end[k] && g.cell_col[ptr[k]] < from) ++ptr[k];
            for (uint32_t q = ptr[k]; q < end[k] && g.cell_col[q] <= col + 2; ++q) {
                h.nb[h.count] = q;
                h.drow[h.count] = row_off[k];
                h.dcol[h.count] = static_cast<int8_t>(g.cell_col[q] - col);
                ++h.count;
            }
        }
        visit(static_cast<const Neighbourhood&>(h));
    }
}

}  // namespace host::mapper::detail
