// Junctions: which incoming lane continues into which outgoing lane, and a junction lanelet for each such
// connection whose two sides start exactly at the incoming lane's end points and end exactly at the outgoing
// lane's start points, so the routing graph (shared nodes) connects them.
#include <algorithm>
#include <cmath>
#include <sstream>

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
            if (tok.find("left") != std::string::npos && tok.find("merge") == std::string::npos) turns.push_back(Turn::kLeft);
            else if (tok.find("right") != std::string::npos && tok.find("merge") == std::string::npos) turns.push_back(Turn::kRight);
            else if (tok == "reverse") turns.push_back(Turn::kUTurn);
            else turns.push_back(Turn::kThrough);  // through, none, merge_to_*, empty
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
            if (std::find(tl[static_cast<std::size_t>(k)].begin(), tl[static_cast<std::size_t>(k)].end(), turn) != tl[static_cast<std::size_t>(k)].end())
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

class JunctionMaker {
public:
    JunctionMaker(const LaneletConfig& cfg, double lane_w, hdmap::Map& map, std::string road_id)
        : cfg_(cfg), lane_w_(lane_w), map_(map), road_id_(std::move(road_id)) {}

    void lanelet(const ArmLane& in, const ArmLane& out, bool u_turn) {
        // A U-turn's sides start and end side by side: fixed handles make a loop instead of a straight return.
        const double h = u_turn ? 1.5 * lane_w_ : -1.0;
        hdmap::Lane lane;
        lane.source_id = numbered("j", static_cast<long long>(map_.lanes.size()));
        lane.road_id = road_id_;
        lane.kind = "road";
        lane.is_intersection = true;
        lane.left = {boundary(bezier(in.left, in.dir, out.left, out.dir, cfg_.junction_step_m, h))};
        lane.right = {boundary(bezier(in.right, in.dir, out.right, out.dir, cfg_.junction_step_m, h))};
        lane.centerline_local = bezier(0.5 * (in.left + in.right), in.dir, 0.5 * (out.left + out.right), out.dir,
                                       cfg_.junction_step_m, h);
        lane.successors = {out.lane};
        map_.lanes[static_cast<std::size_t>(in.lane)].successors.push_back(static_cast<int>(map_.lanes.size()));
        map_.lanes.push_back(std::move(lane));
        ++made_;
    }
    int made() const { return made_; }

private:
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
    double lane_w_;
    hdmap::Map& map_;
    std::string road_id_;
    int made_ = 0;
};

}  // namespace

int connect_vertex(const std::vector<Arm>& arms, const LaneletConfig& cfg, double lane_w, hdmap::Map& map,
                   int* u_turns, const std::string& road_id) {
    JunctionMaker jm(cfg, lane_w, map, road_id);
    if (arms.size() == 1) {
        // A dead end: turn on the lane nearest the centre line (left in right-hand traffic) into the same side.
        const Arm& a = arms[0];
        if (!cfg.dead_end_u_turns || a.in.empty() || a.out.empty()) return 0;
        const ArmLane& in = cfg.left_hand_traffic ? a.in.back() : a.in.front();
        const ArmLane& out = cfg.left_hand_traffic ? a.out.back() : a.out.front();
        jm.lanelet(in, out, true);
        if (u_turns) ++*u_turns;
        return jm.made();
    }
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
                jm.lanelet(a.in[static_cast<std::size_t>(li)], arms[j].out[static_cast<std::size_t>(lo)], false);
    }
    return jm.made();
}

}  // namespace host::lanelet::detail
