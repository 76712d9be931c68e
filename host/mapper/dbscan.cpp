// Grid-hash exact DBSCAN. Phases, each parallel over blocks of cells:
//  1. core flags: a cell with >= min_pts points is all core (its diagonal is below eps); otherwise the points of
//     the 5 x 5 cells around it are gathered once and each of its points counts them (SSE2, branch-free);
//  2. core points moved to the front of their cell, so later phases scan only the core prefix;
//  3. cells with a core point are joined by a lock-free union-find when some pair of their core points is
//     within eps (same-cell core points are always joined);
//  4. clusters numbered by their smallest core-point input index (scikit-learn's order);
//  5. border points take the smallest cluster among their core neighbours.
#include "host/mapper/dbscan.h"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include "host/mapper/dbscan_grid.h"
#include "host/mapper/error.h"
#include "host/mapper/parallel.h"

namespace host::mapper {
namespace {

using detail::Grid;

constexpr size_t kCellBlock = 256;  // cells per unit of dynamic work (~650 points of lane data)

inline bool within(const double* p, const double* q, double eps2) {
    const double dx = p[0] - q[0], dy = p[1] - q[1];
    return dx * dx + dy * dy <= eps2;
}

// How many of the m points (xs[j], ys[j]) are within eps of (px, py): within()'s expression, two or four points
// per step. SSE2 double arithmetic rounds exactly as the scalar code (no fused multiply-add), so the decision is
// bit for bit within()'s. GCC leaves the plain loop scalar here ("no vectype"), hence the intrinsics.
inline size_t count_within(double px, double py, const double* xs, const double* ys, size_t m, double eps2) {
    size_t j = 0, count = 0;
#if defined(__SSE2__)
    const __m128d vx = _mm_set1_pd(px), vy = _mm_set1_pd(py), ve = _mm_set1_pd(eps2);
    __m128i a0 = _mm_setzero_si128(), a1 = _mm_setzero_si128();
    for (; j + 4 <= m; j += 4) {
        const __m128d dx0 = _mm_sub_pd(vx, _mm_loadu_pd(xs + j)), dy0 = _mm_sub_pd(vy, _mm_loadu_pd(ys + j));
        const __m128d dx1 = _mm_sub_pd(vx, _mm_loadu_pd(xs + j + 2)), dy1 = _mm_sub_pd(vy, _mm_loadu_pd(ys + j + 2));
        const __m128d d0 = _mm_add_pd(_mm_mul_pd(dx0, dx0), _mm_mul_pd(dy0, dy0));
        const __m128d d1 = _mm_add_pd(_mm_mul_pd(dx1, dx1), _mm_mul_pd(dy1, dy1));
        a0 = _mm_sub_epi64(a0, _mm_castpd_si128(_mm_cmple_pd(d0, ve)));  // a true lane is all ones: -1
        a1 = _mm_sub_epi64(a1, _mm_castpd_si128(_mm_cmple_pd(d1, ve)));
    }
    const __m128i a = _mm_add_epi64(a0, a1);
    count = static_cast<size_t>(_mm_cvtsi128_si64(a) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(a, a)));
#endif
    for (; j < m; ++j) {
        const double dx = px - xs[j], dy = py - ys[j];
        count += dx * dx + dy * dy <= eps2 ? 1 : 0;
    }
    return count;
}

// Concurrent union-find over cells: roots only ever link to a smaller root, so no cycle can form, and a failed
// compare-exchange means another thread linked the root first: retry from the new roots.
class AtomicUnionFind {
public:
    explicit AtomicUnionFind(size_t n) : parent_(n) {
        for (size_t i = 0; i < n; ++i) parent_[i] = static_cast<uint32_t>(i);
    }
    uint32_t find(uint32_t x) {
        for (;;) {
            uint32_t p = at(x).load(std::memory_order_acquire);
            if (p == x) return x;
            const uint32_t gp = at(p).load(std::memory_order_acquire);
            if (gp != p) at(x).compare_exchange_weak(p, gp, std::memory_order_acq_rel);  // path halving
            x = gp;
        }
    }
    void unite(uint32_t a, uint32_t b) {
        for (;;) {
            a = find(a);
            b = find(b);
            if (a == b) return;
            if (a < b) std::swap(a, b);
            uint32_t expected = a;
            if (at(a).compare_exchange_strong(expected, b, std::memory_order_acq_rel)) return;
        }
    }

private:
    std::atomic_ref<uint32_t> at(uint32_t i) { return std::atomic_ref<uint32_t>(parent_[i]); }
    detail::Buffer<uint32_t> parent_;
};

// Phase 1: the core flag of every point, in cell order.
detail::Buffer<uint8_t> core_flags(const Grid& g, double eps2, int min_pts, int threads) {
    detail::Buffer<uint8_t> core(g.perm.size());
    const size_t need = static_cast<size_t>(min_pts);
    detail::parallel_blocks(threads, g.n_cells(), kCellBlock, [&](size_t lo, size_t hi) {
        // A cell of at least min_pts points is all core (its diagonal is below eps).
        for (size_t c = lo; c < hi; ++c)
            if (g.cell_begin[c + 1] - g.cell_begin[c] >= need)
                std::fill(core.begin() + g.cell_begin[c], core.begin() + g.cell_begin[c + 1], uint8_t{1});
        // The other cells: their neighbour cells' points gathered once per cell into separate x and y arrays,
        // then every point of the cell counts them in one branch-free loop the compiler vectorizes. Lane points
        // leave a few points per cell (2.5 on average in the benchmark), so the gather is shared by few points
        // but still beats a per-point walk over 24 cells with a reach test each.
        std::vector<double> nx, ny;
        detail::for_each_neighbourhood(
            g, static_cast<uint32_t>(lo), static_cast<uint32_t>(hi),
            [&](uint32_t c) { return g.cell_begin[c + 1] - g.cell_begin[c] < need; },
            [&](const detail::Neighbourhood& h) {
                const uint32_t b = g.cell_begin[h.cell], e = g.cell_begin[h.cell + 1];
                size_t m = 0;
                for (int k = 0; k < h.count; ++k)
                    m += h.nb[k] == h.cell ? 0 : g.cell_begin[h.nb[k] + 1] - g.cell_begin[h.nb[k]];
                if (m + (e - b) < need) {  // not enough points around for any core point
                    std::fill(core.begin() + b, core.begin() + e, uint8_t{0});
                    return;
                }
                if (nx.size() < m + detail::kGatherPad)
                    nx.resize(m + detail::kGatherPad), ny.resize(m + detail::kGatherPad);
                // kGatherPad points per cell are copied unconditionally (the surplus is overwritten by the next
                // cell or lies past m); only bigger cells take the loop.
                m = 0;
                for (int k = 0; k < h.count; ++k) {
                    const uint32_t q = h.nb[k];
                    if (q == h.cell) continue;
                    const uint32_t j0 = g.cell_begin[q], size = g.cell_begin[q + 1] - j0;
                    const double* src = &g.xy[2 * size_t{j0}];
                    for (size_t u = 0; u < detail::kGatherPad; ++u) {
                        nx[m + u] = src[2 * u];
                        ny[m + u] = src[2 * u + 1];
                    }
                    for (size_t u = detail::kGatherPad; u < size; ++u) {  // within the size reserved above
                        nx[m + u] = src[2 * u];
                        ny[m + u] = src[2 * u + 1];
                    }
                    m += size;
                }
                for (uint32_t i = b; i < e; ++i) {
                    const size_t count =
                        count_within(g.xy[2 * size_t{i}], g.xy[2 * size_t{i} + 1], nx.data(), ny.data(), m, eps2);
                    core[i] = count + (e - b) >= need ? 1 : 0;
                }
            });
    });
    return core;
}

// Phase 2: reorders each cell core-first; returns the number of core points per cell.
detail::Buffer<uint32_t> core_first(Grid& g, detail::Buffer<uint8_t>& core, int threads) {
    detail::Buffer<uint32_t> n_core(g.n_cells());
    detail::parallel_blocks(threads, g.n_cells(), kCellBlock * 4, [&](size_t lo, size_t hi) {
        for (size_t c = lo; c < hi; ++c) {
            uint32_t w = g.cell_begin[c];
            for (uint32_t i = g.cell_begin[c]; i < g.cell_begin[c + 1]; ++i) {
                if (!core[i]) continue;
                if (i != w) {
                    std::swap(g.xy[2 * size_t{i}], g.xy[2 * size_t{w}]);
                    std::swap(g.xy[2 * size_t{i} + 1], g.xy[2 * size_t{w} + 1]);
                    std::swap(g.perm[i], g.perm[w]);
                    std::swap(core[i], core[w]);
                }
                ++w;
            }
            n_core[c] = w - g.cell_begin[c];
        }
    });
    return n_core;
}

// True when some core point of cell a is within eps of some core point of cell b.
bool cores_touch(const Grid& g, const detail::Buffer<uint32_t>& n_core, uint32_t a, uint32_t b, double eps2) {
    const uint32_t ab = g.cell_begin[a], ae = ab + n_core[a];
    const uint32_t bb = g.cell_begin[b], be = bb + n_core[b];
    for (uint32_t i = ab; i < ae; ++i)
        for (uint32_t j = bb; j < be; ++j)
            if (within(&g.xy[2 * size_t{i}], &g.xy[2 * size_t{j}], eps2)) return true;
    return false;
}

// Phases 3 and 4: the cluster id of every cell (-1 for a cell without core points) and the cluster count.
detail::Buffer<int32_t> cluster_cells(const Grid& g, const detail::Buffer<uint32_t>& n_core, double eps2, int threads,
                                      int32_t& n_clusters) {
    const size_t n_cells = g.n_cells();
    AtomicUnionFind uf(n_cells);
    detail::parallel_blocks(threads, n_cells, kCellBlock, [&](size_t lo, size_t hi) {
        detail::for_each_neighbourhood<true>(
            g, static_cast<uint32_t>(lo), static_cast<uint32_t>(hi), [&](uint32_t c) { return n_core[c] > 0; },
            [&](const detail::Neighbourhood& h) {
                const uint32_t c = h.cell;
                uint32_t root = uf.find(c);  // refreshed after each union (another thread may link it too)
                for (int k = 0; k < h.count; ++k) {
                    const uint32_t q = h.nb[k];
                    if (n_core[q] == 0 || uf.find(q) == root) continue;
                    if (cores_touch(g, n_core, c, q, eps2)) {
                        uf.unite(c, q);
                        root = uf.find(c);
                    }
                }
            });
    });
    // Smallest core input index per cell, then per root (in place: a root's slot is read only for itself).
    constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
    detail::Buffer<uint32_t> min_index(n_cells);
    std::fill(min_index.begin(), min_index.end(), kNone);
    for (size_t c = 0; c < n_cells; ++c)
        for (uint32_t i = g.cell_begin[c]; i < g.cell_begin[c] + n_core[c]; ++i)
            min_index[c] = std::min(min_index[c], g.perm[i]);
    detail::Buffer<uint32_t> root(n_cells);
    std::vector<std::pair<uint32_t, uint32_t>> roots;  // (smallest core index, root cell)
    for (size_t c = 0; c < n_cells; ++c) {
        if (n_core[c] == 0) continue;
        root[c] = uf.find(static_cast<uint32_t>(c));
        if (root[c] != c) min_index[root[c]] = std::min(min_index[root[c]], min_index[c]);
    }
    for (size_t c = 0; c < n_cells; ++c)
        if (n_core[c] > 0 && root[c] == c) roots.emplace_back(min_index[c], static_cast<uint32_t>(c));
    std::sort(roots.begin(), roots.end());
    detail::Buffer<int32_t> cluster(n_cells);
    std::fill(cluster.begin(), cluster.end(), -1);
    for (size_t k = 0; k < roots.size(); ++k) cluster[roots[k].second] = static_cast<int32_t>(k);
    for (size_t c = 0; c < n_cells; ++c)
        if (n_core[c] > 0) cluster[c] = cluster[root[c]];
    n_clusters = static_cast<int32_t>(roots.size());
    return cluster;
}

// Phase 5: labels and core flags in input order. Labels are found in cell order (each thread writes its own
// blocks) and then scattered: written straight to input order, two threads would share cache lines at random.
void write_labels(const Grid& g, const detail::Buffer<uint32_t>& n_core, const detail::Buffer<int32_t>& cluster,
                  double eps2, int threads, DbscanResult& out) {
    constexpr int32_t kNone = std::numeric_limits<int32_t>::max();
    detail::Buffer<int32_t> sorted(g.perm.size());
    detail::parallel_blocks(threads, g.n_cells(), kCellBlock, [&](size_t lo, size_t hi) {
        for (size_t c = lo; c < hi; ++c)
            std::fill(sorted.begin() + g.cell_begin[c], sorted.begin() + g.cell_begin[c] + n_core[c], cluster[c]);
        detail::for_each_neighbourhood(
            g, static_cast<uint32_t>(lo), static_cast<uint32_t>(hi),
            [&](uint32_t c) { return g.cell_begin[c] + n_core[c] < g.cell_begin[c + 1]; },
            [&](const detail::Neighbourhood& h) {
                const uint32_t c = h.cell;
                for (uint32_t i = g.cell_begin[c] + n_core[c]; i < g.cell_begin[c + 1]; ++i) {
                    // A border point of a cell with core points is within eps of all of them.
                    int32_t best = n_core[c] > 0 ? cluster[c] : kNone;
                    const double* p = &g.xy[2 * size_t{i}];
                    double ux, uy;
                    detail::cell_units(g, p, h.row, h.col, ux, uy);
                    for (int k = 0; k < h.count; ++k) {
                        const uint32_t q = h.nb[k];
                        if (n_core[q] == 0 || cluster[q] >= best ||
                            detail::cell_out_of_reach(g, ux, uy, h.drow[k], h.dcol[k]))
                            continue;
                        for (uint32_t j = g.cell_begin[q], je = j + n_core[q]; j < je; ++j)
                            if (within(p, &g.xy[2 * size_t{j}], eps2)) {
                                best = cluster[q];
                                break;
                            }
                    }
                    sorted[i] = best == kNone ? -1 : -2 - best;  // -2 - id: a border point (not core)
                }
            });
    });
    const size_t n = g.perm.size();
    detail::parallel_blocks(n < (size_t{1} << 17) ? 1 : threads, n, size_t{1} << 16, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i) {
            const int32_t v = sorted[i];
            out.labels[g.perm[i]] = v >= -1 ? v : -2 - v;
            out.is_core[g.perm[i]] = v >= 0 ? 1 : 0;
        }
    });
}

void check_parameters(size_t n, double eps_m, int min_pts, int threads) {
    if (!(eps_m > 0.0) || !std::isfinite(eps_m)) throw Error("dbscan: eps_m must be finite and > 0");
    if (min_pts < 1) throw Error("dbscan: min_pts must be >= 1, got " + std::to_string(min_pts));
    if (threads < 1) throw Error("dbscan: threads must be >= 1, got " + std::to_string(threads));
    if (n >= std::numeric_limits<uint32_t>::max() - 1)
        throw Error("dbscan: at most 2^32 - 2 points, got " + std::to_string(n));
}

}  // namespace

DbscanResult dbscan(const double* xy, size_t n, double eps_m, int min_pts, int threads) {
    check_parameters(n, eps_m, min_pts, threads);
    // Workers are parked threads (parallel.h), so a second thread pays from ~2k points per thread on
    // (1e4 lane points: 1.1 ms on one thread, 0.6-0.9 ms on two).
    threads = static_cast<int>(std::clamp<size_t>(n / 2048, 1, static_cast<size_t>(threads)));
    const double eps2 = eps_m * eps_m;
    DbscanResult out;
    out.labels.assign(n, -1);
    out.is_core.assign(n, 0);
    if (n == 0) return out;
    Grid g = detail::build_grid(xy, n, eps_m, threads);
    detail::Buffer<uint8_t> core = core_flags(g, eps2, min_pts, threads);
    const detail::Buffer<uint32_t> n_core = core_first(g, core, threads);
    core = {};
    const detail::Buffer<int32_t> cluster = cluster_cells(g, n_core, eps2, threads, out.n_clusters);
    write_labels(g, n_core, cluster, eps2, threads, out);
    return out;
}

DbscanResult dbscan(std::span<const Eigen::Vector2d> points, double eps_m, int min_pts, int threads) {
    static_assert(sizeof(Eigen::Vector2d) == 2 * sizeof(double), "Vector2d must be two packed doubles");
    return dbscan(points.empty() ? nullptr : points.data()->data(), points.size(), eps_m, min_pts, threads);
}

DbscanResult dbscan_brute_force(const double* xy, size_t n, double eps_m, int min_pts) {
    check_parameters(n, eps_m, min_pts, 1);
    const double eps2 = eps_m * eps_m;
    DbscanResult out;
    out.labels.assign(n, -1);
    out.is_core.assign(n, 0);
    for (size_t i = 0; i < n; ++i) {
        size_t count = 0;
        for (size_t j = 0; j < n; ++j) count += within(&xy[2 * i], &xy[2 * j], eps2) ? 1 : 0;
        out.is_core[i] = count >= static_cast<size_t>(min_pts) ? 1 : 0;
    }
    // scikit-learn's expansion: clusters grow depth-first from core points in index order.
    std::vector<size_t> stack;
    for (size_t s = 0; s < n; ++s) {
        if (out.labels[s] != -1 || !out.is_core[s]) continue;
        const int32_t id = out.n_clusters++;
        out.labels[s] = id;
        stack.push_back(s);
        while (!stack.empty()) {
            const size_t i = stack.back();
            stack.pop_back();
            for (size_t j = 0; j < n; ++j) {
                if (out.labels[j] != -1 || !within(&xy[2 * i], &xy[2 * j], eps2)) continue;
                out.labels[j] = id;
                if (out.is_core[j]) stack.push_back(j);
            }
        }
    }
    return out;
}

}  // namespace host::mapper
