// build_lanelets: the stages of detail.h run in order, and their pieces and junctions written into the map.
#include <algorithm>
#include <cmath>
#include <string>

#include "host/lanelet/detail.h"

namespace host::lanelet {

using namespace detail;

void check_config(const LaneletConfig& c) {
    auto positive = [](double v, const char* name) {
        if (!(v > 0)) throw hdmap::Error(std::string("build_lanelets: ") + name + " must be positive");
    };
    positive(c.min_lane_width_m, "min_lane_width_m");
    positive(c.default_lane_width_m, "default_lane_width_m");
    positive(c.station_step_m, "station_step_m");
    positive(c.duplicate_merge_m, "duplicate_merge_m");
    positive(c.track_gate_m, "track_gate_m");
    positive(c.snap_m, "snap_m");
    positive(c.junction_step_m, "junction_step_m");
    positive(c.u_turn_radius_m, "u_turn_radius_m");
    if (!(c.data_edge_margin_m >= 0)) throw hdmap::Error("build_lanelets: data_edge_margin_m must be >= 0");
    if (!(c.max_lane_width_m >= c.min_lane_width_m))
        throw hdmap::Error("build_lanelets: max_lane_width_m must be >= min_lane_width_m");
    if (!(c.max_angle_deg > 0 && c.max_angle_deg < 90))
        throw hdmap::Error("build_lanelets: max_angle_deg must be in (0, 90)");
    if (!(c.reach_margin_m >= 0 && c.reference_smoothing_m >= 0 && c.max_gap_m >= 0 && c.max_link_gap_m >= 0 &&
          c.min_track_m >= 0 && c.min_piece_m >= 0 && c.junction_margin_m >= 0 && c.simplify_m >= 0 &&
          c.max_unpainted_end_m >= 0 && c.junction_tail_dev_m >= 0 && c.junction_tail_window_m >= 0 &&
          c.junction_tail_max_m >= 0 && c.clip_margin_m >= 0 && c.recentre_max_m >= 0 && c.recentre_inside_m >= 0 &&
          c.recentre_window_m >= 0))
        throw hdmap::Error("build_lanelets: margins, gaps and lengths must be >= 0");
    // Bounds that keep station counts and loops finite (the settings come from the command line, --lanelet): no
    // length beyond 10 km, no step below 5 cm, no angle beyond 180 degrees.
    for (const double v : {c.min_lane_width_m,
                           c.max_lane_width_m,
                           c.default_lane_width_m,
                           c.reference_smoothing_m,
                           c.reach_margin_m,
                           c.recentre_max_m,
                           c.recentre_inside_m,
                           c.recentre_window_m,
                           c.duplicate_merge_m,
                           c.track_gate_m,
                           c.max_gap_m,
                           c.max_link_gap_m,
                           c.link_gate_m,
                           c.min_track_m,
                           c.min_piece_m,
                           c.snap_m,
                           c.junction_margin_m,
                           c.max_unpainted_end_m,
                           c.data_edge_margin_m,
                           c.u_turn_radius_m,
                           c.simplify_m,
                           c.junction_tail_dev_m,
                           c.junction_tail_window_m,
                           c.junction_tail_max_m,
                           c.clip_margin_m})
        if (!(v <= 1e4)) throw hdmap::Error("build_lanelets: lengths must be <= 10000 m");
    if (!(c.station_step_m >= 0.05 && c.station_step_m <= 100 && c.junction_step_m >= 0.05 && c.junction_step_m <= 100))
        throw hdmap::Error("build_lanelets: station_step_m and junction_step_m must be in [0.05, 100]");
    for (const double v : {c.chain_max_deg, c.straight_max_deg, c.u_turn_min_deg})
        if (!(v >= 0 && v <= 180)) throw hdmap::Error("build_lanelets: angles must be in [0, 180] degrees");
}

namespace {

class Emitter {
public:
    Emitter(hdmap::Map& out, const LaneletConfig& cfg) : out_(out), cfg_(cfg) {}

    // The piece's slots as boundaries (in the driving direction of the lanes they bound; a line between the two
    // directions keeps the chain's direction) and its lanes; fills PieceLane::id.
    void piece(Piece& p) {
        std::vector<int> index(p.slots.size());
        for (std::size_t s = 0; s < p.slots.size(); ++s) {
            bool along = false, any = false;
            for (const PieceLane& l : p.lanes)
                if (l.a == static_cast<int>(s) || l.b == static_cast<int>(s)) any = true, along = along || l.dir > 0;
            hdmap::Boundary b;
            b.source_id = numbered("b", static_cast<long long>(out_.boundaries.size()));
            b.road_id = p.road_id;
            b.type = p.slots[s].type;
            b.points_local = simplify(p.slots[s].pts, cfg_.simplify_m);
            if (any && !along) std::reverse(b.points_local.begin(), b.points_local.end());
            if (p.slots[s].track < 0) ++virtual_;
            index[s] = static_cast<int>(out_.boundaries.size());
            out_.boundaries.push_back(std::move(b));
        }
        for (PieceLane& l : p.lanes) {
            hdmap::Lane lane;
            lane.source_id = numbered("l", static_cast<long long>(out_.lanes.size()));
            lane.road_id = p.road_id;
            lane.kind = "road";
            const int left = l.dir > 0 ? l.a : l.b, right = l.dir > 0 ? l.b : l.a;
            lane.left = {index[static_cast<std::size_t>(left)]};
            lane.right = {index[static_cast<std::size_t>(right)]};
            const Slot& sa = p.slots[static_cast<std::size_t>(l.a)];
            const Slot& sb = p.slots[static_cast<std::size_t>(l.b)];
            lane.centerline_local = simplify(midline(sa.pts, sb.pts, static_cast<int>(sa.pts.size())), cfg_.simplify_m);
            if (l.dir < 0) std::reverse(lane.centerline_local.begin(), lane.centerline_local.end());
            l.id = static_cast<int>(out_.lanes.size());
            out_.lanes.push_back(std::move(lane));
        }
    }
    int virtual_boundaries() const { return virtual_; }

private:
    hdmap::Map& out_;
    const LaneletConfig& cfg_;
    int virtual_ = 0;
};

// A road end where the data stops (LaneletConfig::data_box): outside the box or within its margin of the edge.
bool at_data_edge(const Eigen::Vector2d& p, const LaneletConfig& cfg) {
    if (!cfg.data_box) return false;
    const auto& [lo, hi] = *cfg.data_box;
    const double inside = std::min({p.x() - lo.x(), hi.x() - p.x(), p.y() - lo.y(), hi.y() - p.y()});
    return inside < cfg.data_edge_margin_m;
}

// The lanes of a chain's end piece that arrive at (in) or leave (out) the vertex there, leftmost first.
Arm arm_of(const Chain& ch, const Piece& p, bool at_end) {
    Arm arm;
    arm.at_end = at_end;
    arm.out_dir = at_end ? ch.out_end : ch.out_start;
    arm.turn_lanes = at_end ? ch.turn_at_end : ch.turn_at_start;
    for (const PieceLane& l : p.lanes) {
        const Slot& sa = p.slots[static_cast<std::size_t>(l.a)];
        const Slot& sb = p.slots[static_cast<std::size_t>(l.b)];
        // The lane's own direction over its last (first) few metres: the paint's, where the OSM line may be off.
        const std::size_t n = sa.pts.size(), back = std::min<std::size_t>(n - 1, 3);
        const std::size_t i1 = at_end ? n - 1 : back, i0 = at_end ? n - 1 - back : 0;
        const Eigen::Vector2d chord = sa.pts[i1] + sb.pts[i1] - sa.pts[i0] - sb.pts[i0];
        const Eigen::Vector2d t = chord.norm() > 1e-9 ? Eigen::Vector2d(chord.normalized())
                                                      : ch.tangent[static_cast<std::size_t>(at_end ? p.k1 : p.k0)];
        const Eigen::Vector2d pa = at_end ? sa.pts.back() : sa.pts.front(),
                              pb = at_end ? sb.pts.back() : sb.pts.front();
        ArmLane al;
        al.lane = l.id;
        al.left = l.dir > 0 ? pa : pb;
        al.right = l.dir > 0 ? pb : pa;
        al.dir = l.dir * t;
        const bool incoming = (l.dir > 0) == at_end;
        (incoming ? arm.in : arm.out).push_back(al);
    }
    // Lanes along the chain are listed left to right already; lanes against it are listed right to left.
    auto leftmost_first = [&](std::vector<ArmLane>& v, bool along) {
        if (!along) std::reverse(v.begin(), v.end());
    };
    leftmost_first(arm.in, at_end);
    leftmost_first(arm.out, !at_end);
    return arm;
}

}  // namespace

LaneletStats build_lanelets(hdmap::Map& map, std::span<const LaneletRoad> roads, const LaneletConfig& cfg) {
    check_config(cfg);
    LaneletStats st;
    st.roads = static_cast<int>(roads.size());
    Network net = build_network(roads, cfg);
    st.chains = static_cast<int>(net.chains.size());
    st.recentred_chains = recentre_chains(net, map, cfg);
    std::vector<bool> used;
    const std::vector<std::vector<Track>> tracks = find_tracks(net, map, cfg, &used);
    hdmap::Map out;
    out.crs = map.crs;
    out.source_crs = map.source_crs;
    out.problems = map.problems;
    Emitter emit(out, cfg);
    std::vector<std::vector<Piece>> pieces(net.chains.size());
    for (std::size_t c = 0; c < net.chains.size(); ++c) {
        st.tracks += static_cast<int>(tracks[c].size());
        std::vector<PieceLink> links;
        pieces[c] = build_pieces(net.chains[c], tracks[c], net, cfg, &links);
        for (Piece& p : pieces[c]) emit.piece(p);
        for (const PieceLink& l : links) {
            const int from =
                pieces[c][static_cast<std::size_t>(l.from_piece)].lanes[static_cast<std::size_t>(l.from_lane)].id;
            const int to =
                pieces[c][static_cast<std::size_t>(l.to_piece)].lanes[static_cast<std::size_t>(l.to_lane)].id;
            out.lanes[static_cast<std::size_t>(from)].successors.push_back(to);
        }
        st.pieces += static_cast<int>(pieces[c].size());
    }
    st.road_lanelets = static_cast<int>(out.lanes.size());
    for (std::size_t v = 0; v < net.vertices.size(); ++v) {
        std::vector<Arm> arms;
        for (const auto& [c, at_end] : net.vertices[v].arms) {
            const auto& ps = pieces[static_cast<std::size_t>(c)];
            if (ps.empty()) continue;
            Arm arm = arm_of(net.chains[static_cast<std::size_t>(c)], at_end ? ps.back() : ps.front(), at_end);
            arm.chain = c;
            arms.push_back(std::move(arm));
        }
        if (arms.size() == 1 && at_data_edge(net.vertices[v].p, cfg)) {
            ++st.data_edge_ends;
            continue;
        }
        const std::string road_id = numbered("node:", net.vertices[v].node);
        st.junction_lanelets += connect_vertex(arms, cfg, out, &st.u_turns, road_id);
    }
    st.virtual_boundaries = emit.virtual_boundaries() + (static_cast<int>(out.lanes.size()) - st.road_lanelets) * 2;
    // Lines no road took (paint inside junctions, on car parks, far from any OSM way) stay in the map as lines
    // without lanes, as Lanelet2 maps keep painted lines that bound no lanelet.
    for (std::size_t b = 0; b < map.boundaries.size(); ++b)
        if (!used[b] && map.boundaries[b].type != hdmap::BoundaryType::kNone &&
            map.boundaries[b].points_local.size() >= 2) {
            out.boundaries.push_back(map.boundaries[b]);
            ++st.lines_unused;
        }
    map = std::move(out);
    return st;
}

LaneletRoad lanelet_road(const osm::Road& road, const geo::LocalFrame& frame, double width_m) {
    LaneletRoad r;
    r.way_id = road.way_id;
    for (const geo::LatLon& p : road.geometry) r.centre_local.push_back(frame.to_local(p));
    r.node_ids = road.node_ids;
    r.width_m = width_m;
    r.oneway = road.oneway == osm::Oneway::kReversible ? osm::Oneway::kNo : road.oneway;
    r.lanes = road.lanes;
    r.lanes_forward = road.lanes_forward;
    r.lanes_backward = road.lanes_backward;
    r.turn_lanes = road.turn_lanes;
    r.turn_lanes_forward = road.turn_lanes_forward;
    r.turn_lanes_backward = road.turn_lanes_backward;
    r.roundabout = road.roundabout;
    return r;
}

}  // namespace host::lanelet
