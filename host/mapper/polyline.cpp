#include "host/mapper/polyline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace host::mapper {
namespace {

// Arc length at each vertex of a polyline (0 at the first).
std::vector<double> arc_lengths(const std::vector<Eigen::Vector2d>& line) {
    std::vector<double> s(line.size(), 0.0);
    for (size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    return s;
}

// The point at arc length a on the line (s: its arc_lengths), clamped to the line's ends.
Eigen::Vector2d point_at_arc(const std::vector<Eigen::Vector2d>& line, const std::vector<double>& s, double a) {
    if (a <= 0.0) return line.front();
    if (a >= s.back()) return line.back();
    const size_t k = static_cast<size_t>(std::upper_bound(s.begin(), s.end(), a) - s.begin());
    const double len = s[k] - s[k - 1];
    return len > 0.0 ? line[k - 1] + (a - s[k - 1]) / len * (line[k] - line[k - 1]) : line[k];
}

struct Voxels {
    std::vector<Eigen::Vector2d> centre;
    std::vector<double> weight;
};

Voxels voxelize(std::span<const Eigen::Vector2d> points, double side_m) {
    std::vector<std::pair<std::pair<int64_t, int64_t>, size_t>> key(points.size());
    for (size_t i = 0; i < points.size(); ++i)
        key[i] = {{static_cast<int64_t>(std::floor(points[i].x() / side_m)),
                   static_cast<int64_t>(std::floor(points[i].y() / side_m))},
                  i};
    std::sort(key.begin(), key.end());
    Voxels v;
    for (size_t i = 0; i < key.size();) {
        size_t j = i;
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (; j < key.size() && key[j].first == key[i].first; ++j) sum += points[key[j].second];
        v.centre.push_back(sum / static_cast<double>(j - i));
        v.weight.push_back(static_cast<double>(j - i));
        i = j;
    }
    return v;
}

}  // namespace

namespace detail {

// Hops longer than link_m cost quadratically more, so the path follows the lane and crosses a gap only where it
// must. Every voxel pair is an edge: O(n^2).
void dense_dijkstra(const std::vector<Eigen::Vector2d>& c, size_t src, double link_m, std::vector<double>& dist,
                    std::vector<int32_t>& pred) {
    // The unsettled voxels are kept in plain arrays in index order, a settled one marked by open = +inf until the
    // arrays are compacted (when half their entries are settled), so the relaxation is branch-free and runs two
    // voxels a step with SSE2. The arithmetic and the order (the lowest index among equal distances settles first)
    // are those of the plain loops: the same distances and predecessors, bit for bit.
    const size_t n = c.size();
    constexpr double kInf = std::numeric_limits<double>::infinity();
    dist.assign(n, kInf);
    pred.assign(n, -1);
    if (n == 0) return;
    std::vector<double> x(n), y(n), d(n, kInf), open(n, 0.0), p(n, -1.0);  // p: the predecessor, exact in a double
    std::vector<int32_t> id(n);
    for (size_t k = 0; k < n; ++k) x[k] = c[k].x(), y[k] = c[k].y(), id[k] = static_cast<int32_t>(k);
    size_t m = n, settled = 0, j = src;
    d[j] = 0.0;
    for (size_t it = 0; it < n; ++it) {
        const int32_t u = id[j];
        dist[static_cast<size_t>(u)] = d[j], pred[static_cast<size_t>(u)] = static_cast<int32_t>(p[j]);
        open[j] = kInf;
        ++settled;
        const double du = d[j], ux = x[j], uy = y[j];
        double* __restrict dd = d.data();
        double* __restrict pp = p.data();
        const double* __restrict xx = x.data();
        const double* __restrict yy = y.data();
        const double* __restrict oo = open.data();
        size_t t = 0;
#if defined(__SSE2__)
        // Two voxels a step, the same IEEE operations in the same order as the loop below.
        const __m128d vux = _mm_set1_pd(ux), vuy = _mm_set1_pd(uy), vdu = _mm_set1_pd(du), vl = _mm_set1_pd(link_m);
        const __m128d vu = _mm_set1_pd(static_cast<double>(u));
        for (; t + 2 <= m; t += 2) {
            const __m128d dx = _mm_sub_pd(_mm_loadu_pd(xx + t), vux), dy = _mm_sub_pd(_mm_loadu_pd(yy + t), vuy);
            const __m128d h = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy)));
            const __m128d long_hop = _mm_div_pd(_mm_mul_pd(h, h), vl), short_hop = _mm_cmple_pd(h, vl);
            const __m128d w = _mm_or_pd(_mm_and_pd(short_hop, h), _mm_andnot_pd(short_hop, long_hop));
            const __m128d cand = _mm_add_pd(_mm_add_pd(vdu, w), _mm_loadu_pd(oo + t));
            const __m128d old = _mm_loadu_pd(dd + t), better = _mm_cmplt_pd(cand, old);
            _mm_storeu_pd(dd + t, _mm_or_pd(_mm_and_pd(better, cand), _mm_andnot_pd(better, old)));
            _mm_storeu_pd(pp + t, _mm_or_pd(_mm_and_pd(better, vu), _mm_andnot_pd(better, _mm_loadu_pd(pp + t))));
        }
#endif
        for (; t < m; ++t) {
            const double dx = xx[t] - ux, dy = yy[t] - uy;
            const double h = std::sqrt(dx * dx + dy * dy), long_hop = h * h / link_m;
            const double w = h <= link_m ? h : long_hop;
            const double cand = du + w + oo[t];  // +inf for a settled voxel: never below its distance
            const bool better = cand < dd[t];
            dd[t] = better ? cand : dd[t];
            pp[t] = better ? static_cast<double>(u) : pp[t];
        }
        double best = kInf;
        size_t next = m;
        for (size_t t = 0; t < m; ++t)
            if (const double v = dd[t] + oo[t]; v < best) best = v, next = t;
        if (next == m) break;  // the rest is unreachable: the plain loop would settle it and change nothing
        if (2 * settled > m) {
            size_t w = 0;
            for (size_t t = 0; t < m; ++t) {
                if (open[t] != 0.0) continue;
                if (t == next) next = w;
                x[w] = x[t], y[w] = y[t], d[w] = d[t], p[w] = p[t], id[w] = id[t], open[w] = 0.0;
                ++w;
            }
            m = w, settled = 0;
        }
        j = next;
    }
}

}  // namespace detail

double segment_distance2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p, double& t) {
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (a + t * ab - p).squaredNorm();
}

namespace {

// The one body of each, over points at(0..n-1): a stored polyline, or one read backwards.
template <class At>
double length_of(size_t n, const At& at) {
    double s = 0.0;
    for (size_t i = 1; i < n; ++i) s += (at(i) - at(i - 1)).norm();
    return s;
}

template <class At>
double distance_to(size_t n, const At& at, const Eigen::Vector2d& p, double* arc_m) {
    if (n == 0) return std::numeric_limits<double>::infinity();
    double best = (at(0) - p).squaredNorm(), best_arc = 0.0, arc = 0.0;
    for (size_t i = 1; i < n; ++i) {
        double t;
        const double d2 = segment_distance2(at(i - 1), at(i), p, t);
        const double seg = (at(i) - at(i - 1)).norm();
        if (d2 < best) {
            best = d2;
            best_arc = arc + t * seg;
        }
        arc += seg;
    }
    if (arc_m) *arc_m = best_arc;
    return std::sqrt(best);
}

}  // namespace

double polyline_length(const std::vector<Eigen::Vector2d>& line) { return polyline_length(PolylineView{line}); }

double polyline_length(const PolylineView& line) {
    const auto& q = line.points;
    const size_t n = q.size();
    if (line.reversed) return length_of(n, [&](size_t i) -> const Eigen::Vector2d& { return q[n - 1 - i]; });
    return length_of(n, [&](size_t i) -> const Eigen::Vector2d& { return q[i]; });
}

double distance_to_polyline(const std::vector<Eigen::Vector2d>& line, const Eigen::Vector2d& p, double* arc_m) {
    return distance_to_polyline(PolylineView{line}, p, arc_m);
}

double distance_to_polyline(const PolylineView& line, const Eigen::Vector2d& p, double* arc_m) {
    const auto& q = line.points;
    const size_t n = q.size();
    if (line.reversed)
        return distance_to(
            n, [&](size_t i) -> const Eigen::Vector2d& { return q[n - 1 - i]; }, p, arc_m);
    return distance_to(
        n, [&](size_t i) -> const Eigen::Vector2d& { return q[i]; }, p, arc_m);
}

std::vector<Eigen::Vector2d> PolylineView::copy() const {
    std::vector<Eigen::Vector2d> out(points.begin(), points.end());
    if (reversed) std::reverse(out.begin(), out.end());
    return out;
}

std::vector<Eigen::Vector2d> simplify(const std::vector<Eigen::Vector2d>& line, double tol_m) {
    if (line.size() <= 2) return line;
    std::vector<uint8_t> keep(line.size(), 0);
    keep.front() = keep.back() = 1;
    std::vector<std::pair<size_t, size_t>> stack = {{0, line.size() - 1}};
    while (!stack.empty()) {
        const auto [a, b] = stack.back();
        stack.pop_back();
        double worst = -1.0;
        size_t at = a;
        for (size_t i = a + 1; i < b; ++i) {
            double t;
            const double d2 = segment_distance2(line[a], line[b], line[i], t);
            if (d2 > worst) {
                worst = d2;
                at = i;
            }
        }
        if (worst > tol_m * tol_m) {
            keep[at] = 1;
            stack.emplace_back(a, at);
            stack.emplace_back(at, b);
        }
    }
    std::vector<Eigen::Vector2d> out;
    for (size_t i = 0; i < line.size(); ++i)
        if (keep[i]) out.push_back(line[i]);
    return out;
}

std::vector<Eigen::Vector2d> fit_polyline(std::span<const Eigen::Vector2d> points, const PolylineOptions& o) {
    // The spine search is O(voxels^2): coarser voxels keep a very long lane below ~3000 of them.
    double side = o.voxel_m;
    Voxels v = voxelize(points, side);
    while (v.centre.size() > 3000) v = voxelize(points, side *= 1.5);
    const size_t n = v.centre.size();
    if (n < 2) return {};
    std::vector<double> dist;
    std::vector<int32_t> pred;
    detail::dense_dijkstra(v.centre, 0, o.link_m, dist, pred);
    const size_t s = static_cast<size_t>(std::max_element(dist.begin(), dist.end()) - dist.begin());
    detail::dense_dijkstra(v.centre, s, o.link_m, dist, pred);
    const size_t t = static_cast<size_t>(std::max_element(dist.begin(), dist.end()) - dist.begin());
    std::vector<Eigen::Vector2d> spine;
    for (int32_t k = static_cast<int32_t>(t); k >= 0; k = pred[static_cast<size_t>(k)])
        spine.push_back(v.centre[static_cast<size_t>(k)]);
    std::reverse(spine.begin(), spine.end());
    if (spine.size() < 2) return {};

    // Average the voxels near the spine per arc-length bin.
    const double length = polyline_length(spine);
    const size_t n_bins = static_cast<size_t>(std::floor(length / o.bin_m)) + 1;
    std::vector<Eigen::Vector2d> sum(n_bins, Eigen::Vector2d::Zero());
    std::vector<double> w(n_bins, 0.0);
    for (size_t k = 0; k < n; ++k) {
        double arc;
        if (distance_to_polyline(spine, v.centre[k], &arc) > o.corridor_m) continue;
        const size_t b = std::min(n_bins - 1, static_cast<size_t>(arc / o.bin_m));
        sum[b] += v.weight[k] * v.centre[k];
        w[b] += v.weight[k];
    }
    // End bins cut by a tile border or a split hold a sliver of the line's width: drop the thin ones.
    std::vector<double> sorted_w;
    for (const double x : w)
        if (x > 0.0) sorted_w.push_back(x);
    if (sorted_w.empty()) return {};
    std::nth_element(sorted_w.begin(), sorted_w.begin() + static_cast<std::ptrdiff_t>(sorted_w.size() / 2),
                     sorted_w.end());
    const double thin = o.end_bin_min_share * sorted_w[sorted_w.size() / 2];
    size_t first = 0, last = n_bins;
    while (first < last && w[first] < thin) ++first;
    while (last > first && w[last - 1] < thin) --last;
    std::vector<Eigen::Vector2d> line;
    for (size_t b = first; b < last; ++b)
        if (w[b] > 0.0) line.push_back(sum[b] / w[b]);
    if (line.size() < 2) return {};
    std::vector<Eigen::Vector2d> smooth = line;
    for (size_t i = 1; i + 1 < line.size(); ++i) smooth[i] = 0.25 * line[i - 1] + 0.5 * line[i] + 0.25 * line[i + 1];
    return simplify(smooth, o.simplify_tol_m);
}

std::vector<std::vector<Eigen::Vector2d>> split_at_kinks(const std::vector<Eigen::Vector2d>& line, double window_m,
                                                         double max_turn_rad) {
    if (max_turn_rad <= 0.0 || line.size() < 3 || window_m <= 0.0) return {line};
    const std::vector<double> s = arc_lengths(line);
    const auto at = [&](double a) { return point_at_arc(line, s, a); };
    std::vector<double> turn(line.size(), 0.0);
    for (size_t i = 1; i + 1 < line.size(); ++i) {
        // Half a window on each side at least: a turn measured over a few centimetres near an end is noise.
        if (s[i] < 0.5 * window_m || s.back() - s[i] < 0.5 * window_m) continue;
        const Eigen::Vector2d u = line[i] - at(s[i] - window_m), v = at(s[i] + window_m) - line[i];
        if (u.norm() == 0.0 || v.norm() == 0.0) continue;
        turn[i] = std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0));
    }
    std::vector<size_t> cuts;
    for (size_t i = 1; i + 1 < line.size();) {
        if (turn[i] <= max_turn_rad) {
            ++i;
            continue;
        }
        size_t best = i;
        for (; i + 1 < line.size() && turn[i] > max_turn_rad; ++i)
            if (turn[i] > turn[best]) best = i;
        cuts.push_back(best);
    }
    std::vector<std::vector<Eigen::Vector2d>> out;
    size_t from = 0;
    for (const size_t c : cuts) {
        out.emplace_back(line.begin() + static_cast<std::ptrdiff_t>(from),
                         line.begin() + static_cast<std::ptrdiff_t>(c) + 1);
        from = c;
    }
    out.emplace_back(line.begin() + static_cast<std::ptrdiff_t>(from), line.end());
    return out;
}

std::vector<std::vector<Eigen::Vector2d>> split_across(const std::vector<Eigen::Vector2d>& line,
                                                       std::span<const Eigen::Vector2d> points,
                                                       const AcrossOptions& o) {
    if (o.max_angle_rad <= 0.0 || line.size() < 2 || points.empty() || o.radius_m <= 0.0 || o.step_m <= 0.0)
        return {line};
    const std::vector<double> s = arc_lengths(line);
    if (s.back() <= 0.0) return {line};
    // The points by grid cell of side radius_m, sorted: a sample's neighbours lie in the 3 x 3 cells around it.
    const double r = o.radius_m, r2 = r * r;
    using Key = std::pair<int64_t, int64_t>;
    auto key = [&](const Eigen::Vector2d& q) -> Key {
        return {static_cast<int64_t>(std::floor(q.x() / r)), static_cast<int64_t>(std::floor(q.y() / r))};
    };
    std::vector<std::pair<Key, uint32_t>> cells(points.size());
    for (size_t i = 0; i < points.size(); ++i) cells[i] = {key(points[i]), static_cast<uint32_t>(i)};
    std::sort(cells.begin(), cells.end());
    enum : uint8_t { kOpen, kAgree, kAcross };
    const double cos_max = std::cos(std::min(o.max_angle_rad, 1.5707963267948966));
    const size_t n = static_cast<size_t>(std::floor(s.back() / o.step_m)) + 1;
    std::vector<uint8_t> kind(n, kOpen);
    std::vector<double> arc(n);
    size_t seg = 1;
    for (size_t k = 0; k < n; ++k) {
        arc[k] = std::min(static_cast<double>(k) * o.step_m, s.back());
        while (seg + 1 < line.size() && s[seg] < arc[k]) ++seg;
        const double len = s[seg] - s[seg - 1];
        if (len <= 0.0) continue;
        const Eigen::Vector2d t = (line[seg] - line[seg - 1]) / len;
        const Eigen::Vector2d c = line[seg - 1] + (arc[k] - s[seg - 1]) * t;
        // Spread of the points within radius_m: its major axis and how elongated it is.
        double m = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
        const Key kc = key(c);
        for (int64_t dx = -1; dx <= 1; ++dx) {
            const Key lo{kc.first + dx, kc.second - 1}, hi{kc.first + dx, kc.second + 1};
            auto it = std::lower_bound(cells.begin(), cells.end(), std::make_pair(lo, uint32_t{0}));
            for (; it != cells.end() && it->first <= hi; ++it) {
                const Eigen::Vector2d d = points[it->second] - c;
                if (d.squaredNorm() > r2) continue;
                m += 1.0, sx += d.x(), sy += d.y(), sxx += d.x() * d.x(), sxy += d.x() * d.y(), syy += d.y() * d.y();
            }
        }
        if (m < 4.0) continue;
        const double mx = sx / m, my = sy / m;
        const double cxx = sxx / m - mx * mx, cxy = sxy / m - mx * my, cyy = syy / m - my * my;
        const double half = 0.5 * (cxx + cyy), root = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
        const double major = half + root, minor = half - root;
        if (major <= 0.0 || minor > 0.25 * major) continue;
        const double theta = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);
        const double along = std::abs(std::cos(theta) * t.x() + std::sin(theta) * t.y());
        kind[k] = along >= cos_max ? kAgree : kAcross;
    }
    // Stretches between agreeing samples (or the line's ends) with enough across samples are removed.
    std::vector<std::pair<double, double>> keep;
    double from = 0.0;
    for (size_t k = 0; k < n;) {
        if (kind[k] == kAgree) {
            ++k;
            continue;
        }
        const size_t a = k;
        size_t across = 0;
        for (; k < n && kind[k] != kAgree; ++k) across += kind[k] == kAcross;
        if (static_cast<double>(across) * o.step_m < o.min_across_m ||
            static_cast<double>(across) < o.min_share * static_cast<double>(k - a))
            continue;
        const double cut_lo = a == 0 ? 0.0 : arc[a - 1], cut_hi = k == n ? s.back() : arc[k];
        if (cut_lo > from) keep.emplace_back(from, cut_lo);
        from = cut_hi;
    }
    if (keep.empty() && from == 0.0) return {line};
    if (from < s.back()) keep.emplace_back(from, s.back());
    // The line between arc lengths u and v, its cut ends interpolated.
    std::vector<std::vector<Eigen::Vector2d>> out;
    for (const auto& [u, v] : keep) {
        if (v <= u) continue;
        std::vector<Eigen::Vector2d>& piece = out.emplace_back();
        piece.push_back(point_at_arc(line, s, u));
        for (size_t i = 0; i < line.size(); ++i)
            if (s[i] > u && s[i] < v) piece.push_back(line[i]);
        piece.push_back(point_at_arc(line, s, v));
    }
    return out;
}

}  // namespace host::mapper
