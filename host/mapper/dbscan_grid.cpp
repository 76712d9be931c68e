// Sorting points into the DBSCAN grid: bounding box, cell side, one packed 64-bit key per point
// (row | column | input index) sorted by a parallel LSD radix sort, then runs of equal keys become cells.
#include "host/mapper/dbscan_grid.h"

#include <barrier>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <tuple>

#include "host/mapper/error.h"
#include "host/mapper/parallel.h"

namespace host::mapper::detail {
namespace {

std::string format_g(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

struct Box {
    double x0 = std::numeric_limits<double>::infinity(), y0 = x0;
    double x1 = -x0, y1 = -x0;
    bool finite = true;
};

Box bounding_box(const double* xy, size_t n, int threads) {
    std::vector<Box> part(static_cast<size_t>(threads));
    run_on_threads(threads, [&](int t) {
        Box b;
        const size_t lo = n * t / threads, hi = n * (t + 1) / threads;
        for (size_t i = lo; i < hi; ++i) {
            const double x = xy[2 * i], y = xy[2 * i + 1];
            b.finite &= std::isfinite(x) && std::isfinite(y);
            b.x0 = std::min(b.x0, x);
            b.x1 = std::max(b.x1, x);
            b.y0 = std::min(b.y0, y);
            b.y1 = std::max(b.y1, y);
        }
        part[static_cast<size_t>(t)] = b;
    });
    Box box;
    for (const Box& b : part) {
        box.finite &= b.finite;
        box.x0 = std::min(box.x0, b.x0);
        box.x1 = std::max(box.x1, b.x1);
        box.y0 = std::min(box.y0, b.y0);
        box.y1 = std::max(box.y1, b.y1);
    }
    return box;
}

// Stable LSD radix sort of a on bits [lo_bit, lo_bit + n_bits), digits of at most 11 bits so that one thread's
// histogram stays in L1. Stability keeps equal cells in input-index order.
void radix_sort(Buffer<uint64_t>& a, int lo_bit, int n_bits, int threads) {
    if (n_bits <= 0 || a.size() < 2) return;
    const size_t n = a.size();
    Buffer<uint64_t> tmp(n);
    const int passes = (n_bits + 11) / 12;
    const int width = (n_bits + passes - 1) / passes;
    const size_t buckets = size_t{1} << width;
    const uint64_t mask = buckets - 1;
    std::vector<size_t> hist(static_cast<size_t>(threads) * buckets);
    std::barrier sync(threads);
    run_on_threads(threads, [&](int t) {
        uint64_t* src = a.data();
        uint64_t* dst = tmp.data();
        const size_t lo = n * t / threads, hi = n * (t + 1) / threads;
        size_t* h = hist.data() + static_cast<size_t>(t) * buckets;
        for (int p = 0; p < passes; ++p) {
            const int shift = lo_bit + p * width;
            std::fill(h, h + buckets, size_t{0});
            for (size_t i = lo; i < hi; ++i) ++h[(src[i] >> shift) & mask];
            sync.arrive_and_wait();
            if (t == 0) {
                size_t sum = 0;
                for (size_t d = 0; d < buckets; ++d)
                    for (int u = 0; u < threads; ++u) {
                        size_t& c = hist[static_cast<size_t>(u) * buckets + d];
                        const size_t count = c;
                        c = sum;
                        sum += count;
                    }
            }
            sync.arrive_and_wait();
            for (size_t i = lo; i < hi; ++i) dst[h[(src[i] >> shift) & mask]++] = src[i];
            sync.arrive_and_wait();
            std::swap(src, dst);
        }
    });
    if (passes % 2 == 1) a.swap(tmp);
}

// Fills the cells and rows of a cell-sorted sequence; cell_of(pos) gives (row, column) of sorted position pos.
// Two passes (count, then fill) so that every array is allocated once at its final size. Branch-free: about
// every other point starts a cell in lane data, which a predictor cannot guess; each slot is written always and
// the write position advances only at a new cell or row (the arrays have one spare slot for that).
template <class CellOf>
void build_cells(Grid& g, size_t n, CellOf&& cell_of) {
    size_t n_cells = 1, n_rows = 1;
    auto [prev_row, prev_col] = cell_of(0);
    for (size_t i = 1; i < n; ++i) {
        const auto [row, col] = cell_of(i);
        const bool new_row = row != prev_row;
        n_rows += new_row;
        n_cells += new_row | (col != prev_col);
        prev_row = row;
        prev_col = col;
    }
    g.cell_begin.resize(n_cells + 1);
    g.cell_col.resize(n_cells + 1);
    g.row_begin.resize(n_rows + 1);
    g.row_index.resize(n_rows + 1);
    size_t c = 0, r = 0;
    prev_row = -1;
    prev_col = -1;
    for (size_t i = 0; i < n; ++i) {
        const auto [row, col] = cell_of(i);
        const bool new_row = row != prev_row, new_cell = new_row | (col != prev_col);
        g.row_begin[r] = static_cast<uint32_t>(c);
        g.row_index[r] = row;
        r += new_row;
        g.cell_begin[c] = static_cast<uint32_t>(i);
        g.cell_col[c] = col;
        c += new_cell;
        prev_row = row;
        prev_col = col;
    }
    g.cell_col.resize(n_cells);
    g.row_index.resize(n_rows);
    g.cell_begin[n_cells] = static_cast<uint32_t>(n);
    g.row_begin[n_rows] = static_cast<uint32_t>(n_cells);
}

}  // namespace

Grid build_grid(const double* xy, size_t n, double eps_m, int threads) {
    Grid g;
    if (n == 0) {
        g.cell_begin.resize(1);
        g.cell_begin[0] = 0;
        g.row_begin.resize(1);
        g.row_begin[0] = 0;
        return g;
    }
    // The bounding box and the sort synchronize their threads several times (barriers, each a futex round trip on
    // a VM): below ~256k points one thread is faster (1e5 lane points: 1.41 ms on one, 1.55 ms on two).
    const int sort_threads = n < (size_t{1} << 18) ? 1 : threads;
    const Box box = bounding_box(xy, n, sort_threads);
    if (!box.finite) throw Error("dbscan: a point coordinate is not finite");
    // fl(x - x0) errs relative to the difference, so rounding in floor((x - x0) / side) moves a cell boundary by
    // a few ulps of the extent at most, whatever the coordinates' magnitude; the margin
    // keeps every cell's diagonal below eps (same-cell points are always neighbours) and twice its side above
    // eps (neighbours are never more than 2 cells apart). See docs/design/mapper.md "DBSCAN".
    const double extent = std::max(box.x1 - box.x0, box.y1 - box.y0);
    const double ulp = extent * DBL_EPSILON;
    const double side = eps_m / std::numbers::sqrt2 * (1.0 - 1e-12) - 16.0 * ulp;
    if (!(side - 8.0 * ulp > 0.5 * eps_m * (1.0 + 1e-12)))
        throw Error("dbscan: eps_m " + format_g(eps_m) + " is below the resolution of a point set of extent " +
                    format_g(extent) + " m");
    const double inv_side = 1.0 / side;
    g.x0 = box.x0;
    g.y0 = box.y0;
    g.inv_side = inv_side;
    g.reach_units2 = (eps_m * inv_side) * (eps_m * inv_side) * (1.0 + 1e-9);
    g.slack_units = 16.0 * ulp * inv_side + 1e-9;
    // x >= x0, so fl(x - x0) * inv_side >= 0 and truncation is floor (without a libm call per coordinate).
    const auto col_of = [&](double x) { return static_cast<int64_t>((x - box.x0) * inv_side); };
    const auto row_of = [&](double y) { return static_cast<int64_t>((y - box.y0) * inv_side); };
    const int col_bits = std::bit_width(static_cast<uint64_t>(col_of(box.x1)));
    const int row_bits = std::bit_width(static_cast<uint64_t>(row_of(box.y1)));
    const int idx_bits = std::bit_width(static_cast<uint64_t>(n - 1));

    g.perm.resize(n);
    if (col_bits + row_bits + idx_bits <= 64) {
        Buffer<uint64_t> key(n);
        parallel_blocks(threads, n, 1 << 16, [&](size_t lo, size_t hi) {
            for (size_t i = lo; i < hi; ++i) {
                const uint64_t cell = (static_cast<uint64_t>(row_of(xy[2 * i + 1])) << col_bits) |
                                      static_cast<uint64_t>(col_of(xy[2 * i]));
                key[i] = (cell << idx_bits) | i;
            }
        });
        radix_sort(key, idx_bits, col_bits + row_bits, sort_threads);
        const uint64_t idx_mask = (uint64_t{1} << idx_bits) - 1;
        const uint64_t col_mask = (uint64_t{1} << col_bits) - 1;
        for (size_t i = 0; i < n; ++i) g.perm[i] = static_cast<uint32_t>(key[i] & idx_mask);
        build_cells(g, n, [&](size_t i) {
            const uint64_t cell = key[i] >> idx_bits;
            return std::pair<int64_t, int64_t>(static_cast<int64_t>(cell >> col_bits),
                                               static_cast<int64_t>(cell & col_mask));
        });
    } else {
        // A grid too fine for one 64-bit key (tiny eps over a wide extent): a comparison sort, rarely taken.
        std::vector<std::tuple<int64_t, int64_t, uint32_t>> key(n);
        for (size_t i = 0; i < n; ++i) key[i] = {row_of(xy[2 * i + 1]), col_of(xy[2 * i]), static_cast<uint32_t>(i)};
        std::sort(key.begin(), key.end());
        for (size_t i = 0; i < n; ++i) g.perm[i] = std::get<2>(key[i]);
        build_cells(g, n,
                    [&](size_t i) { return std::pair<int64_t, int64_t>(std::get<0>(key[i]), std::get<1>(key[i])); });
    }
    // kGatherPad spare points after the last: DBSCAN's gathers copy a fixed number of points per cell.
    g.xy.resize(2 * (n + kGatherPad));
    std::fill(g.xy.begin() + 2 * n, g.xy.end(), 0.0);
    parallel_blocks(threads, n, 1 << 15, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i) {
            g.xy[2 * i] = xy[2 * size_t{g.perm[i]}];
            g.xy[2 * i + 1] = xy[2 * size_t{g.perm[i]} + 1];
        }
    });
    return g;
}

}  // namespace host::mapper::detail
