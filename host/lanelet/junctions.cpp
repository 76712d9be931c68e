// Junctions: which incoming lane continues into which outgoing lane, and a junction lanelet for each such
// connection whose two sides start exactly at the incoming lane's end points and end exactly at the outgoing
// lane's start points, so the routing graph (shared nodes) connects them.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

#include "host/lanelet/detail.h"

namespace host::lanelet::detail {
namespace {

enum class Turn { kLeft, kThrough, kRight, kUTurn };

double turn_deg(const Eigen::Vector2d& in, const Eigen::Vector2d& out) {
    return std::atan2(cross(in, out), in.dot(out)) * 180.0 / M_PI;
}

// The turn from arm a's incoming lanes to arm b's outgoing lanes. Through where the lanes turn less than
// straight_max_deg, or the roads themselves do at the node (a ring road curves between its trimmed ends).
Turn classify(const Arm& a, const Arm& b, const LaneletConfig& cfg) {
    const double lanes = turn_deg(a.in.front().dir, b.out.front().dir);
    const double road = turn_deg(-a.out_dir, b.out_dir);
    if (std::abs(lanes) > cfg.u_turn_min_deg && std::abs(road) > cfg.u_turn_min_deg) return Turn::kUTurn;
    if (std::min(std::abs(lanes), std::abs(road)) <= cfg.straight_max_deg) return Turn::kThrough;
    return lanes > 0 ? Turn::kLeft : Turn::kRight;
}

// turn:lanes, one set of turns per lane from left to right; empty if it does not parse.
std::vector<std::vector<Turn>> parse_turn_lanes(const std::string& value) {
    std::vector<std::vector<Turn>> lanes;
    if (value.empty()) return lanes;
    std::stringstream ss(value);
    std::string lane;
    while (std::getline(ss, lane, '|')) {
        std::vector<Turn> turns;
        std::stringstream ls(lane);
        std::string tok;
        while (std::getline(ls, tok, ';')) {
            if (tok.find("left") != std::string::npos && tok.find("merge") == std::string::npos)
                turns.push_back(Turn::kLeft);
            else if (tok.find("right") != std::string::npos && tok.find("merge") == std::string::npos)
                turns.push_back(Turn::kRight);
            else if (tok == "reverse")
                turns.push_back(Turn::kUTurn);
            else
                turns.push_back(Turn::kThrough);  // through, none, merge_to_*, empty
        }
        if (turns.empty()) turns.push_back(Turn::kThrough);
        lanes.push_back(std::move(turns));
    }
    if (!value.empty() && value.back() == '|') lanes.push_back({Turn::kThrough});
    return lanes;
}

using Pairs = std::vector<std::pair<int, int>>;  // (incoming index, outgoing index)

// Lane-by-lane mapping of n_in onto n_out lanes, counted from the centre-line side (left in right-hand
// traffic): extra incoming lanes join the outermost outgoing one, extra outgoing lanes take the outermost
// incoming one.
Pairs by_order(int n_in, int n_out, bool from_right) {
    Pairs p;
    for (int k = 0; k < std::max(n_in, n_out); ++k) {
        const int i = std::min(k, n_in - 1), o = std::min(k, n_out - 1);
        p.push_back(from_right ? std::pair{n_in - 1 - i, n_out - 1 - o} : std::pair{i, o});
    }
    return p;
}

// The connections of arm a into arm b: (incoming lane of a, outgoing lane of b).
Pairs connections(const Arm& a, const Arm& b, Turn turn, bool only_exit, const std::vector<std::vector<Turn>>& tl,
                  const LaneletConfig& cfg) {
    const int n_in = static_cast<int>(a.in.size()), n_out = static_cast<int>(b.out.size());
    if (!tl.empty()) {  // turn:lanes: the lanes marked for this turn, mapped in lateral order
        std::vector<int> lanes;
        for (int k = 0; k < n_in; ++k)
            if (std::find(tl[static_cast<std::size_t>(k)].begin(), tl[static_cast<std::size_t>(k)].end(), turn) !=
                tl[static_cast<std::size_t>(k)].end())
                lanes.push_back(k);
        if (lanes.empty()) return {};
        Pairs p;
        const bool from_right = turn == Turn::kRight || (turn == Turn::kThrough && cfg.left_hand_traffic);
        for (const auto& [i, o] : by_order(static_cast<int>(lanes.size()), n_out, from_right))
            p.push_back({lanes[static_cast<std::size_t>(i)], o});
        return p;
    }
    if (turn == Turn::kThrough || only_exit) return by_order(n_in, n_out, cfg.left_hand_traffic);
    if (turn == Turn::kLeft) return {{0, 0}};
    return {{n_in - 1, n_out - 1}};
}

struct Link {
    int arm_in, in, arm_out, out;
    auto key() const { return std::tuple{arm_in, in, arm_out, out}; }
};

// No lane is left without a way on, nor an exit lane without a way in, where the junction has any: such a lane
// takes the connection of its nearest neighbour that has one (a turn into a road of two lanes may take either;
// a lane of a ring that the turn rules left out still leads somewhere).
void complete(const std::vector<Arm>& arms, std::vector<Link>& links) {
    const std::vector<Link> given = links;
    for (std::size_t j = 0; j < arms.size(); ++j)
        for (int o = 0; o < static_cast<int>(arms[j].out.size()); ++o) {
            const Link* best = nullptr;
            bool has = false;
            for (const Link& l : given) {
                if (l.arm_out != static_cast<int>(j)) continue;
                has = has || l.out == o;
                if (!best || std::abs(l.out - o) < std::abs(best->out - o)) best = &l;
            }
            if (!has && best) links.push_back({best->arm_in, best->in, best->arm_out, o});
        }
    for (std::size_t i = 0; i < arms.size(); ++i)
        for (int k = 0; k < static_cast<int>(arms[i].in.size()); ++k) {
            const Link* best = nullptr;
            bool has = false;
            for (const Link& l : given) {
                if (l.arm_in != static_cast<int>(i)) continue;
                has = has || l.in == k;
                if (!best || std::abs(l.in - k) < std::abs(best->in - k)) best = &l;
            }
            if (has || !best) continue;
            const int n_out = static_cast<int>(arms[static_cast<std::size_t>(best->arm_out)].out.size());
            links.push_back({best->arm_in, k, best->arm_out, std::clamp(best->out + (k - best->in), 0, n_out - 1)});
        }
    std::sort(links.begin(), links.end(), [](const Link& a, const Link& b) { return a.key() < b.key(); });
    links.erase(
        std::unique(links.begin(), links.end(), [](const Link& a, const Link& b) { return a.key() == b.key(); }),
        links.end());
}

class JunctionMaker {
public:
    JunctionMaker(const LaneletConfig& cfg, hdmap::Map& map, std::string road_id)
        : cfg_(cfg), map_(map), road_id_(std::move(road_id)) {}

    void lanelet(const ArmLane& in, const ArmLane& out) {
        hdmap::Lane lane = start(in, out);
        lane.left = {boundary(bezier(in.left, in.dir, out.left, out.dir, cfg_.junction_step_m))};
        lane.right = {boundary(bezier(in.right, in.dir, out.right, out.dir, cfg_.junction_step_m))};
        lane.centerline_local =
            bezier(0.5 * (in.left + in.right), in.dir, 0.5 * (out.left + out.right), out.dir, cfg_.junction_step_m);
        finish(std::move(lane), in);
    }
    // A dead end's U-turn: a loop round a turning circle centred 0.75 of its radius beyond the lane ends (the
    // far side driven, the near 0.3 rad of the circle cut off towards the lane ends). The radius is
    // u_turn_radius_m, or the half road plus 2 m where the road is wider (the circle is wider than the road);
    // the sides lie half a lane inside and outside; the ends are exactly the lanes' end points.
    void u_turn(const ArmLane& in, const ArmLane& out, bool left_turn) {
        const Eigen::Vector2d ci = 0.5 * (in.left + in.right), co = 0.5 * (out.left + out.right);
        const double half_w = 0.25 * ((in.left - in.right).norm() + (out.left - out.right).norm());
        const double r = std::max(cfg_.u_turn_radius_m, 0.5 * (co - ci).norm() + half_w + 2.0);
        const Eigen::Vector2d q = 0.5 * (ci + co) + 0.75 * r * in.dir;
        const double sign = left_turn ? 1.0 : -1.0;  // counter-clockwise for a left U-turn
        auto loop = [&](const Eigen::Vector2d& a, const Eigen::Vector2d& b, double r) {
            const double a0 = std::atan2(a.y() - q.y(), a.x() - q.x()) + sign * 0.3;
            double a1 = std::atan2(b.y() - q.y(), b.x() - q.x()) - sign * 0.3;
            while (sign * (a1 - a0) <= 0) a1 += sign * 2 * M_PI;
            const int n = std::max(4, static_cast<int>(std::ceil(r * std::abs(a1 - a0) / cfg_.junction_step_m)));
            Polyline p{a};
            for (int k = 0; k <= n; ++k) {
                const double t = a0 + (a1 - a0) * k / n;
                p.push_back(q + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
            }
            p.push_back(b);
            return p;
        };
        hdmap::Lane lane = start(in, out);
        lane.left = {boundary(loop(in.left, out.left, r - sign * half_w))};
        lane.right = {boundary(loop(in.right, out.right, r + sign * half_w))};
        lane.centerline_local = loop(ci, co, r);
        finish(std::move(lane), in);
    }
    int made() const { return made_; }

private:
    hdmap::Lane start(const ArmLane& /*in*/, const ArmLane& out) const {
        hdmap::Lane lane;
        lane.source_id = numbered("j", static_cast<long long>(map_.lanes.size()));
        lane.road_id = road_id_;
        lane.kind = "road";
        lane.is_intersection = true;
        lane.successors = {out.lane};
        return lane;
    }
    void finish(hdmap::Lane lane, const ArmLane& in) {
        map_.lanes[static_cast<std::size_t>(in.lane)].successors.push_back(static_cast<int>(map_.lanes.size()));
        map_.lanes.push_back(std::move(lane));
        ++made_;
    }
    int boundary(Polyline pts) {
        hdmap::Boundary b;
        b.source_id = numbered("jb", static_cast<long long>(map_.boundaries.size()));
        b.road_id = road_id_;
        b.type = hdmap::BoundaryType::kNone;
        b.points_local = std::move(pts);
        map_.boundaries.push_back(std::move(b));
        return static_cast<int>(map_.boundaries.size()) - 1;
    }

    const LaneletConfig& cfg_;
    hdmap::Map& map_;
    std::string road_id_;
    int made_ = 0;
};

}  // namespace

int connect_vertex(const std::vector<Arm>& arms, const LaneletConfig& cfg, hdmap::Map& map, int* u_turns,
                   const std::string& road_id) {
    JunctionMaker jm(cfg, map, road_id);
    if (arms.size() == 1) {
        // A dead end: round the turning circle from the kerb-side lane into the kerb-side lane (right in
        // right-hand traffic), as one drives round a circle wider than the road.
        const Arm& a = arms[0];
        if (!cfg.dead_end_u_turns || a.in.empty() || a.out.empty()) return 0;
        const ArmLane& in = cfg.left_hand_traffic ? a.in.front() : a.in.back();
        const ArmLane& out = cfg.left_hand_traffic ? a.out.front() : a.out.back();
        jm.u_turn(in, out, !cfg.left_hand_traffic);
        if (u_turns) ++*u_turns;
        return jm.made();
    }
    std::vector<Link> links;
    for (std::size_t i = 0; i < arms.size(); ++i) {
        const Arm& a = arms[i];
        if (a.in.empty()) continue;
        std::vector<std::pair<std::size_t, Turn>> exits;
        for (std::size_t j = 0; j < arms.size(); ++j) {
            if (j == i || arms[j].out.empty()) continue;
            const Turn t = classify(a, arms[j], cfg);
            if (t != Turn::kUTurn) exits.push_back({j, t});
        }
        std::vector<std::vector<Turn>> tl = parse_turn_lanes(a.turn_lanes);
        if (tl.size() != a.in.size()) tl.clear();  // turn:lanes that do not match the lanes found are not used
        for (const auto& [j, turn] : exits)
            for (const auto& [li, lo] : connections(a, arms[j], turn, exits.size() == 1, tl, cfg))
                links.push_back({static_cast<int>(i), li, static_cast<int>(j), lo});
    }
    complete(arms, links);
    for (const Link& l : links)
        jm.lanelet(arms[static_cast<std::size_t>(l.arm_in)].in[static_cast<std::size_t>(l.in)],
                   arms[static_cast<std::size_t>(l.arm_out)].out[static_cast<std::size_t>(l.out)]);
    return jm.made();
}

}  // namespace host::lanelet::detail
