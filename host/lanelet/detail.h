#pragma once
// Internal to host/lanelet: the stages of build_lanelets (docs/design/lanelet.md "Method").
//   network.cpp   roads -> chains (ways split at junctions, joined again through plain continuations), stations
//   tracks.cpp    painted lines -> tracks: lateral offsets along each chain's stations
//   sections.cpp  tracks + OSM tags -> pieces (stretches of one cross-section), their slots and lanes
//   junctions.cpp arms at every junction -> connections and junction lanelets
//   build.cpp     everything -> hdmap::Map boundaries, lanes and successors
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/hdmap/map.h"
#include "host/lanelet/geometry.h"
#include "host/lanelet/lanelet.h"

namespace host::lanelet::detail {

// Traffic of a stretch of road relative to the chain's direction.
enum class Travel { kBoth, kAlong, kAgainst };

// The OSM tags of one stretch of a chain, turned into the chain's direction.
struct Attrs {
    int road = -1;        // index into the input roads
    std::string road_id;  // its way id as text (Boundary::road_id, Lane::road_id)
    Travel travel = Travel::kBoth;
    std::optional<int> lanes, lanes_along, lanes_against;
    double width_m = 0.0;
    bool roundabout = false;  // a ring way (LaneletRoad::roundabout)
    // Same tags for the lanes (the way may differ): no cut is needed between the two stretches.
    bool same_layout(const Attrs& o) const {
        return travel == o.travel && lanes == o.lanes && lanes_along == o.lanes_along &&
               lanes_against == o.lanes_against && width_m == o.width_m && roundabout == o.roundabout;
    }
};

struct Part {
    int k0 = 0, k1 = 0;  // stations covered (inclusive; neighbours share their end station)
    Attrs attrs;
};

// A road from junction to junction: OSM ways split at junction nodes and joined through degree-2 nodes that
// turn less than chain_max_deg. Its stations are the cross-sections every station_step_m.
struct Chain {
    Polyline osm;                          // the OSM centre line in the chain's direction
    Polyline ref;                          // the stations: osm resampled and smoothed
    std::vector<Eigen::Vector2d> tangent;  // unit, at each station
    std::vector<Eigen::Vector2d> normal;   // unit left normal, at each station
    std::vector<Part> parts;
    int v_start = -1, v_end = -1;            // vertices at the two ends
    Eigen::Vector2d out_start = {1, 0};      // the OSM direction away from v_start into the chain
    Eigen::Vector2d out_end = {-1, 0};       // the OSM direction away from v_end into the chain
    std::string turn_at_end, turn_at_start;  // turn:lanes of the traffic arriving at v_end / at v_start
    int stations() const { return static_cast<int>(ref.size()); }
    const Attrs& attrs_at(int k) const;
    Eigen::Vector2d at(int k, double d) const {
        return ref[static_cast<std::size_t>(k)] + d * normal[static_cast<std::size_t>(k)];
    }
};

struct Vertex {
    std::int64_t node = 0;
    Eigen::Vector2d p = Eigen::Vector2d::Zero();
    std::vector<std::pair<int, bool>> arms;  // (chain, at its end) for every chain end here
};

struct Network {
    std::vector<Chain> chains;
    std::vector<Vertex> vertices;
};

Network build_network(std::span<const LaneletRoad> roads, const LaneletConfig& cfg);

// A painted line along a chain: its lateral offset d (left of the chain positive) at the stations it was seen.
struct Track {
    std::vector<int> k;                      // stations, increasing
    std::vector<double> d;                   // offsets there
    std::vector<hdmap::BoundaryType> types;  // the line's type seen there
    std::array<double, 8> votes{};           // metres x confidence per BoundaryType
    hdmap::BoundaryType type = hdmap::BoundaryType::kUnknown;
    int k0() const { return k.front(); }
    int k1() const { return k.back(); }
    double support_m = 0.0;  // seen length
    // Interpolated between the stations it was seen at, constant beyond its ends.
    double d_at(int station) const;
};

// Where a chain's paint lies off its OSM line (more of the lines fit within the carriageway shifted sideways, up
// to recentre_max_m), its stations move onto the paint: a shift per station, a moving median over
// recentre_window_m, then smoothed as the reference line is. Returns the number of chains moved.
int recentre_chains(Network& net, const hdmap::Map& lines, const LaneletConfig& cfg);

// The tracks of every chain (index = chain); (*used)[b] says whether any chain took a cross-section of
// input boundary b.
std::vector<std::vector<Track>> find_tracks(const Network& net, const hdmap::Map& lines, const LaneletConfig& cfg,
                                            std::vector<bool>* used);

// One boundary of a piece: a track, or a virtual line placed relative to tracks or to the chain.
struct Slot {
    int track = -1;  // the track, or -1 for a virtual line
    hdmap::BoundaryType type = hdmap::BoundaryType::kNone;
    std::vector<Eigen::Vector2d> pts;  // at stations k0..k1 of the piece
};
struct PieceLane {
    int a = 0, b = 1;  // slots: a the one with the larger offset (left along the chain), b = a + 1
    int dir = 1;       // +1 travels along the chain, -1 against it
    int id = -1;       // index into the map's lanes once emitted
};
struct Piece {
    int k0 = 0, k1 = 0;
    std::vector<Slot> slots;  // left to right along the chain
    std::vector<PieceLane> lanes;
    std::string road_id;
};

// The pieces of a chain from its tracks; cuts snapped so that neighbours share end points; successor pairs
// (piece, lane) -> (piece, lane) inside the chain appended to *links.
struct PieceLink {
    int from_piece, from_lane, to_piece, to_lane;
};
std::vector<Piece> build_pieces(const Chain& chain, const std::vector<Track>& tracks, const Network& net,
                                const LaneletConfig& cfg, std::vector<PieceLink>* links);

// At the station shared by p (ending there) and q (starting there): slots closer than snap_m become one point;
// a slot that ends or starts there joins the nearest point within a lane width (a lane that closes or opens
// to nothing); lanes whose two sides meet the same two points continue each other (appended to *links, pieces
// numbered pi and qi).
void snap_cut(Piece& p, Piece& q, int pi, int qi, const LaneletConfig& cfg, std::vector<PieceLink>* links);

// Where the half-width of the widest road at a vertex ends, plus the margin: unpainted ends stop there.
double junction_trim_m(const Network& net, int vertex, const LaneletConfig& cfg);

// A lane's end at a junction arm.
struct ArmLane {
    int lane = -1;                // map lane index
    Eigen::Vector2d left, right;  // its end (incoming) or start (outgoing) points, driving frame
    Eigen::Vector2d dir;          // driving direction there
};
struct Arm {
    int chain = -1;
    bool at_end = false;
    Eigen::Vector2d out_dir = {1, 0};  // away from the junction (OSM)
    std::vector<ArmLane> in, out;      // leftmost first in their driving direction
    std::string turn_lanes;            // turn:lanes of the incoming lanes
};

// Junction lanelets for one vertex, appended to map (boundaries kNone, lanes is_intersection, road_id) with
// their successor links. Returns the number of lanelets made; *u_turns counts those at dead ends.
int connect_vertex(const std::vector<Arm>& arms, const LaneletConfig& cfg, hdmap::Map& map, int* u_turns,
                   const std::string& road_id);

}  // namespace host::lanelet::detail
