#include "host/lanelet/geometry.h"

#include "host/hdmap/map.h"

#include <algorithm>
#include <cmath>

namespace host::lanelet::detail {

std::string numbered(const char* prefix, long long n) {
    std::string s(prefix);
    s.append(std::to_string(n));
    return s;
}

double length_m(const Polyline& line) { return hdmap::polyline_length_m(line); }

std::vector<double> arc_lengths(const Polyline& line) {
    std::vector<double> s(line.size(), 0.0);
    for (std::size_t i = 1; i < line.size(); ++i) s[i] = s[i - 1] + (line[i] - line[i - 1]).norm();
    return s;
}

Polyline dedupe(const Polyline& line, double eps_m) {
    Polyline out;
    for (const Eigen::Vector2d& p : line) {
        if (!out.empty() && (p - out.back()).norm() <= eps_m) continue;
        out.push_back(p);
    }
    if (out.size() == 1 && line.size() > 1) out.push_back(line.back());
    return out;
}

Polyline resample(const Polyline& line, double step_m) {
    if (line.size() < 2) return line;
    const std::vector<double> s = arc_lengths(line);
    const double total = s.back();
    Polyline out;
    std::size_t seg = 0;
    for (double at = 0.0; at < total - 0.25 * step_m; at += step_m) {
        while (seg + 2 < line.size() && s[seg + 1] < at) ++seg;
        const double len = s[seg + 1] - s[seg];
        const double t = len > 0 ? std::clamp((at - s[seg]) / len, 0.0, 1.0) : 0.0;
        out.push_back(line[seg] + t * (line[seg + 1] - line[seg]));
    }
    out.push_back(line.back());
    return out;
}

Polyline smooth(const Polyline& line, int half) {
    const int n = static_cast<int>(line.size());
    Polyline out(line.size());
    for (int i = 0; i < n; ++i) {
        const int h = std::min({half, i, n - 1 - i});  // symmetric, so a straight line stays straight at the ends
        Eigen::Vector2d sum = Eigen::Vector2d::Zero();
        for (int k = i - h; k <= i + h; ++k) sum += line[static_cast<std::size_t>(k)];
        out[static_cast<std::size_t>(i)] = sum / (2 * h + 1);
    }
    return out;
}

std::vector<Eigen::Vector2d> tangents(const Polyline& line) {
    std::vector<Eigen::Vector2d> t(line.size(), Eigen::Vector2d(1, 0));
    const std::size_t n = line.size();
    if (n < 2) return t;
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d d = line[std::min(i + 1, n - 1)] - line[i > 0 ? i - 1 : 0];
        if (d.norm() > 1e-12)
            t[i] = d.normalized();
        else if (i > 0)
            t[i] = t[i - 1];
    }
    return t;
}

Eigen::Vector2d direction_from_start(const Polyline& line, double along_m) {
    if (line.size() < 2) return Eigen::Vector2d(1, 0);
    const std::vector<double> s = arc_lengths(line);
    std::size_t i = 1;
    while (i + 1 < line.size() && s[i] < along_m) ++i;
    const Eigen::Vector2d d = line[i] - line[0];
    return d.norm() > 1e-12 ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(1, 0);
}

double distance_to(const Polyline& line, const Eigen::Vector2d& p, double* s_m) {
    double best = 1e300, best_s = 0.0, s = 0.0;
    if (line.size() == 1) best = (p - line[0]).norm();
    for (std::size_t i = 1; i < line.size(); ++i) {
        const Eigen::Vector2d e = line[i] - line[i - 1];
        const double len2 = e.squaredNorm();
        const double t = len2 > 0 ? std::clamp((p - line[i - 1]).dot(e) / len2, 0.0, 1.0) : 0.0;
        const double d = (line[i - 1] + t * e - p).norm();
        if (d < best) best = d, best_s = s + t * std::sqrt(len2);
        s += std::sqrt(len2);
    }
    if (s_m) *s_m = best_s;
    return best;
}

Polyline bezier(const Eigen::Vector2d& p0, const Eigen::Vector2d& d0, const Eigen::Vector2d& p3,
                const Eigen::Vector2d& d3, double step_m, double handle_m) {
    const double chord = (p3 - p0).norm();
    const double h = handle_m >= 0 ? handle_m : 0.4 * chord;
    const Eigen::Vector2d p1 = p0 + h * d0, p2 = p3 - h * d3;
    const int n = std::max(2, static_cast<int>(std::ceil(1.3 * (chord + (handle_m >= 0 ? 2 * h : 0.0)) / step_m)));
    Polyline out{p0};
    for (int k = 1; k < n; ++k) {
        const double t = static_cast<double>(k) / n, u = 1.0 - t;
        out.push_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
    }
    out.push_back(p3);  // exactly, so that the junction lanelet shares the arm's node
    return out;
}

namespace {
void dp(const Polyline& l, std::size_t a, std::size_t b, double eps, std::vector<bool>& keep) {
    if (b <= a + 1) return;
    const Eigen::Vector2d e = l[b] - l[a];
    const double len = e.norm();
    double worst = -1;
    std::size_t at = a;
    for (std::size_t i = a + 1; i < b; ++i) {
        const double d = len > 1e-12 ? std::abs(cross(e, l[i] - l[a])) / len : (l[i] - l[a]).norm();
        if (d > worst) worst = d, at = i;
    }
    if (worst <= eps) return;
    keep[at] = true;
    dp(l, a, at, eps, keep);
    dp(l, at, b, eps, keep);
}
}  // namespace

Polyline simplify(const Polyline& line, double eps_m) {
    if (line.size() < 3 || eps_m <= 0) return line;
    std::vector<bool> keep(line.size(), false);
    keep.front() = keep.back() = true;
    dp(line, 0, line.size() - 1, eps_m, keep);
    Polyline out;
    for (std::size_t i = 0; i < line.size(); ++i)
        if (keep[i]) out.push_back(line[i]);
    return out;
}

bool ray_hits_segment(const Eigen::Vector2d& o, const Eigen::Vector2d& dir, const Eigen::Vector2d& a,
                      const Eigen::Vector2d& b, double& u, double& t) {
    const Eigen::Vector2d e = b - a;
    const double den = cross(dir, e);
    if (std::abs(den) < 1e-12) return false;
    const Eigen::Vector2d r = a - o;
    u = cross(r, e) / den;
    t = cross(r, dir) / den;
    return t >= 0.0 && t <= 1.0;
}

Polyline midline(const Polyline& a, const Polyline& b, int n) {
    const std::vector<double> sa = arc_lengths(a), sb = arc_lengths(b);
    auto at = [](const Polyline& l, const std::vector<double>& s, double f) {
        const double x = f * s.back();
        std::size_t i = 1;
        while (i + 1 < l.size() && s[i] < x) ++i;
        const double len = s[i] - s[i - 1];
        const double t = len > 0 ? std::clamp((x - s[i - 1]) / len, 0.0, 1.0) : 0.0;
        return Eigen::Vector2d(l[i - 1] + t * (l[i] - l[i - 1]));
    };
    Polyline out;
    if (a.size() < 2 || b.size() < 2) return out;
    for (int k = 0; k < n; ++k) {
        const double f = n > 1 ? static_cast<double>(k) / (n - 1) : 0.0;
        out.push_back(0.5 * (at(a, sa, f) + at(b, sb, f)));
    }
    return out;
}

void BoxGrid::add(int item, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    const auto x0 = static_cast<long long>(std::floor(lo.x() / cell_m_)),
               x1 = static_cast<long long>(std::floor(hi.x() / cell_m_));
    const auto y0 = static_cast<long long>(std::floor(lo.y() / cell_m_)),
               y1 = static_cast<long long>(std::floor(hi.y() / cell_m_));
    for (long long x = x0; x <= x1; ++x)
        for (long long y = y0; y <= y1; ++y) cells_[key(x, y)].push_back(item);
    if (static_cast<std::size_t>(item) >= lo_.size())
        lo_.resize(static_cast<std::size_t>(item) + 1), hi_.resize(lo_.size());
    lo_[static_cast<std::size_t>(item)] = lo;
    hi_[static_cast<std::size_t>(item)] = hi;
}

void BoxGrid::query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::vector<int>& out) const {
    out.clear();
    const auto x0 = static_cast<long long>(std::floor(lo.x() / cell_m_)),
               x1 = static_cast<long long>(std::floor(hi.x() / cell_m_));
    const auto y0 = static_cast<long long>(std::floor(lo.y() / cell_m_)),
               y1 = static_cast<long long>(std::floor(hi.y() / cell_m_));
    for (long long x = x0; x <= x1; ++x)
        for (long long y = y0; y <= y1; ++y) {
            const auto it = cells_.find(key(x, y));
            if (it == cells_.end()) continue;
            for (int item : it->second) {
                const auto i = static_cast<std::size_t>(item);
                if (lo_[i].x() <= hi.x() && hi_[i].x() >= lo.x() && lo_[i].y() <= hi.y() && hi_[i].y() >= lo.y())
                    out.push_back(item);
            }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace host::lanelet::detail
