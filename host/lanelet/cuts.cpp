// Cuts between the pieces of a chain: neighbouring pieces share the points of their shared station exactly, so a
// lane and its continuation have the same end points (one OSM node each in the Lanelet2 export).
#include <algorithm>
#include <cmath>
#include <tuple>

#include "host/lanelet/detail.h"

namespace host::lanelet::detail {
namespace {

// Moves a slot's end (at_end) or start onto pos, blending the shift over n stations so no kink is made.
void move_end(Slot& s, bool at_end, const Eigen::Vector2d& pos, int n) {
    const Eigen::Vector2d delta = pos - (at_end ? s.pts.back() : s.pts.front());
    if (delta.squaredNorm() == 0.0) return;
    const int m = static_cast<int>(s.pts.size());
    n = std::clamp(n, 1, m - 1);
    for (int i = 0; i <= n; ++i) {
        const double w = 1.0 - static_cast<double>(i) / n;
        Eigen::Vector2d& q = s.pts[static_cast<std::size_t>(at_end ? m - 1 - i : i)];
        q += w * delta;
    }
    (at_end ? s.pts.back() : s.pts.front()) = pos;  // exactly: the writer shares nodes by exact coordinates
}

}  // namespace

void snap_cut(Piece& p, Piece& q, int pi, int qi, const LaneletConfig& cfg, std::vector<PieceLink>* links) {
    const std::size_t np = p.slots.size(), nq = q.slots.size();
    std::vector<int> node_p(np, -1), node_q(nq, -1);
    std::vector<Eigen::Vector2d> pos;
    auto dist = [&](std::size_t j, std::size_t i) { return (p.slots[j].pts.back() - q.slots[i].pts.front()).norm(); };
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
    for (std::size_t j = 0; j < np; ++j)
        for (std::size_t i = 0; i < nq; ++i)
            if (dist(j, i) < cfg.snap_m) pairs.push_back({dist(j, i), j, i});
    std::sort(pairs.begin(), pairs.end());
    for (const auto& [d, j, i] : pairs) {
        if (node_p[j] >= 0 || node_q[i] >= 0) continue;
        node_p[j] = node_q[i] = static_cast<int>(pos.size());
        pos.push_back(p.slots[j].pts.back());
    }
    const double reach = cfg.min_lane_width_m + cfg.snap_m;
    for (std::size_t j = 0; j < np; ++j) {
        if (node_p[j] >= 0) continue;
        std::size_t best = nq;
        for (std::size_t i = 0; i < nq; ++i)
            if (dist(j, i) < reach && (best == nq || dist(j, i) < dist(j, best))) best = i;
        if (best < nq && node_q[best] >= 0)
            node_p[j] = node_q[best];
        else {
            node_p[j] = static_cast<int>(pos.size());
            pos.push_back(p.slots[j].pts.back());
            if (best < nq) node_q[best] = node_p[j];
        }
    }
    for (std::size_t i = 0; i < nq; ++i) {
        if (node_q[i] >= 0) continue;
        std::size_t best = np;
        for (std::size_t j = 0; j < np; ++j)
            if (dist(j, i) < reach && (best == np || dist(j, i) < dist(best, i))) best = j;
        if (best < np)
            node_q[i] = node_p[best];
        else
            node_q[i] = static_cast<int>(pos.size()), pos.push_back(q.slots[i].pts.front());
    }
    const int blend = std::max(1, static_cast<int>(std::lround(0.5 * cfg.min_piece_m / cfg.station_step_m)));
    for (std::size_t j = 0; j < np; ++j) move_end(p.slots[j], true, pos[static_cast<std::size_t>(node_p[j])], blend);
    for (std::size_t i = 0; i < nq; ++i) move_end(q.slots[i], false, pos[static_cast<std::size_t>(node_q[i])], blend);
    if (!links) return;
    for (std::size_t x = 0; x < p.lanes.size(); ++x)
        for (std::size_t y = 0; y < q.lanes.size(); ++y) {
            const PieceLane& a = p.lanes[x];
            const PieceLane& b = q.lanes[y];
            const int la = node_p[static_cast<std::size_t>(a.a)], ra = node_p[static_cast<std::size_t>(a.b)];
            if (a.dir != b.dir || la == ra || la != node_q[static_cast<std::size_t>(b.a)] ||
                ra != node_q[static_cast<std::size_t>(b.b)])
                continue;
            if (a.dir > 0)
                links->push_back({pi, static_cast<int>(x), qi, static_cast<int>(y)});
            else
                links->push_back({qi, static_cast<int>(y), pi, static_cast<int>(x)});
        }
}

}  // namespace host::lanelet::detail
