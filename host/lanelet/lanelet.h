#pragma once
// Lanelets from lane lines and OpenStreetMap roads: the lanes between a road's painted lines, their driving
// directions, pieces that meet end to end, and junction lanelets that join the arms, so that a Lanelet2 routing
// graph connects the map. Pure (no I/O). See docs/design/lanelet.md.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/geo/geo.h"
#include "host/hdmap/map.h"
#include "host/osm/osm.h"

namespace host::lanelet {

// One OSM way in the map's local frame, with the tags the lanes need.
struct LaneletRoad {
    std::int64_t way_id = 0;
    std::vector<Eigen::Vector2d> centre_local;  // the way's nodes in order, metres in the map's local frame
    // The OSM node ids: one per point, or only the two end nodes (size 2 with more points), or empty (fresh ids).
    // Roads meet where they share a node id; a way is split there, as host::osm::build_road_graph splits it.
    std::vector<std::int64_t> node_ids;
    double width_m = 0.0;  // carriageway width (both directions); <= 0: the lane count x default_lane_width_m
    osm::Oneway oneway = osm::Oneway::kNo;                    // kReversible is treated as two-way
    std::optional<int> lanes, lanes_forward, lanes_backward;  // forward: along the node order
    // turn:lanes values ("left|through;right|right"), the lanes from left to right in the driving direction;
    // turn_lanes is the one-way key. They apply where the way ends in that direction (OSM's convention).
    std::string turn_lanes, turn_lanes_forward, turn_lanes_backward;
    // A roundabout's ring (junction=roundabout): its island lies on the inner side, left of the traffic in
    // right-hand traffic, which decides the side of a lone line (docs/design/lanelet.md "Layout of a piece").
    bool roundabout = false;
};

// A LaneletRoad of an OSM road, projected into frame; width_m as the caller computes it (host/tiling's
// road_width_m in the product), turn:lanes keys included.
LaneletRoad lanelet_road(const osm::Road& road, const geo::LocalFrame& frame, double width_m);

struct LaneletConfig {
    bool left_hand_traffic = false;  // UK, Japan, ...: traffic keeps left, forward lanes lie left of the centre
    // Lines closer than this are one boundary (copies, fragments, a line beside a just-opening lane).
    double min_lane_width_m = 2.3;
    double max_lane_width_m = 4.8;        // a wider gap between two lines holds more than one lane
    double default_lane_width_m = 3.3;    // where neither the paint nor OSM says
    double station_step_m = 1.0;          // cross-sections along the road every this much
    double reference_smoothing_m = 10.0;  // the OSM centre line is smoothed over this window for the normals
    double reach_margin_m = 3.5;          // lines up to half the OSM width plus this from the centre line belong to it
    // An OSM line off its paint: the stations move sideways, up to recentre_max_m (0: never), where more lines lie
    // within half the OSM width plus recentre_inside_m of the moved line (a moving median over recentre_window_m).
    // Off by default: on the aerial tiles and Miami's real OSM it moved the figures both ways by noise-sized
    // amounts (docs/design/lanelet.md "Re-centring").
    double recentre_max_m = 0.0;
    double recentre_inside_m = 0.5;
    double recentre_window_m = 20.0;
    double max_angle_deg = 30.0;     // a line belongs to a road only where it runs (anti)parallel within this
    double duplicate_merge_m = 1.0;  // hits of different lines closer than this on one cross-section are one line
    double track_gate_m = 1.0;       // a line moves at most this far sideways between two stations
    double max_gap_m = 30.0;         // a line unseen for up to this long continues (gaps of a broken detection)
    double max_link_gap_m = 120.0;   // line pieces this far apart and in line (within link_gate_m) are one line
    double link_gate_m = 0.8;
    double min_track_m = 6.0;           // shorter line pieces are noise
    double min_piece_m = 8.0;           // shorter stretches of one cross-section are merged into a neighbour
    double snap_m = 0.9;                // lines of two pieces that meet closer than this are one line at the cut
    double junction_margin_m = 3.0;     // unpainted road ends stop this far beyond the widest half road
    double max_unpainted_end_m = 10.0;  // painted lanes stopping farther from that point run on to this distance
    // A line that bends near a junction (round a kerb's corner) is cut where it leaves its course of the previous
    // junction_tail_window_m by more than junction_tail_dev_m (0: never), within junction_margin_m +
    // max_unpainted_end_m of the junction's widest half road; not at rings (docs/design/lanelet.md "Line tails").
    double junction_tail_dev_m = 0.6;
    double junction_tail_window_m = 10.0;
    double junction_tail_max_m = 6.0;  // ... where that happens no farther than this from the line's end
    double chain_max_deg = 35.0;       // a degree-2 node turning less is a continuation, not a junction
    double straight_max_deg = 35.0;    // turns up to this are "through"
    double u_turn_min_deg = 150.0;     // turns beyond this are U-turns (only made at dead ends)
    bool dead_end_u_turns = true;      // a two-way road that ends gets a U-turn lanelet, except where the data ends:
    // a road end outside data_box (lo, hi corners in the local frame: the imagery's footprint, a --bbox) or less
    // than data_edge_margin_m inside it is where the ways were cut, not a dead end. No box: every end is one.
    std::optional<std::array<Eigen::Vector2d, 2>> data_box;
    double data_edge_margin_m = 20.0;
    // Ways that leave data_box are cut at its edge: no lanelets beyond the imagery, where no line could be seen (a
    // real OSM extract reaches past it: 81 of the 677 lanelets over Miami's sat_19 lay wholly outside).
    bool clip_to_data_box = true;
    double clip_margin_m = 10.0;   // ... this far beyond its edge (the last tiles' lines reach the edge)
    double u_turn_radius_m = 7.5;  // its loop: a turning circle of 10 m kerb radius driven 2.5 m inside
    double junction_step_m = 1.0;  // point spacing of junction lanelets' boundaries
    double simplify_m = 0.02;      // Douglas-Peucker tolerance of the written boundaries (ends kept)
};

// What build_lanelets did, for reports.
struct LaneletStats {
    int roads = 0, chains = 0, pieces = 0, road_lanelets = 0, junction_lanelets = 0, u_turns = 0;
    int data_edge_ends = 0;      // road ends where the data stops (LaneletConfig::data_box): no U-turn
    int recentred_chains = 0;    // chains moved onto their paint (LaneletConfig::recentre_max_m)
    int tracks = 0;              // painted lines found along the roads (after joining pieces)
    int lines_unused = 0;        // input lines no road took a cross-section of (kept as lines without lanes)
    int virtual_boundaries = 0;  // boundaries made where no paint was seen (junction lanelets' sides included)
};

// Builds lanelets for map from its boundaries (the painted lines; road_id is not needed, lines are assigned to
// roads by position) and the region's roads, which must be in map's local frame. map.boundaries are replaced by
// the lanelets' boundaries (the paint resampled across the roads' stations, plus virtual ones) and map.lanes by
// the lanelets (input lines that no road takes any of are kept, unchanged and bounding no lane): one left and
// one right boundary each, both drawn in the lanelet's driving direction except a
// line between the two directions of a road, which is drawn one way (Lanelet2 orients bounds itself); every
// successor shares both end points with its predecessor (the same coordinates, so one OSM node each). Lanes
// have kind "road" and centre lines; junction lanelets are is_intersection with virtual (kNone) sides.
// Deterministic. Throws hdmap::Error for an invalid configuration.
LaneletStats build_lanelets(hdmap::Map& map, std::span<const LaneletRoad> roads, const LaneletConfig& config = {});

// hdmap::Error naming the first field of config that build_lanelets refuses (it checks this first).
void check_config(const LaneletConfig& config);

// The centre line of a lane in its driving direction: Lane::centerline_local if set, else the middle of its
// two sides, oriented as Lanelet2 orients them (geometry::align: the right side lies right of the left one).
std::vector<Eigen::Vector2d> lane_centerline(const hdmap::Map& map, const hdmap::Lane& lane);

// Lanes reachable from lane `from` along successors (from included), as flags per lane.
std::vector<bool> reachable(const hdmap::Map& map, int from);

// The lane graph as GeoJSON (RFC 7946, lon/lat): one LineString feature per lane, its centre line in the
// driving direction, properties id (the lane index), source_id, road_id, successors, predecessors (lane
// indices), is_intersection, left_type / right_type (BoundaryType names) and lane_change_left / _right (the
// side is a broken line). Additive to host/hdmap's map GeoJSON; docs/design/lanelet.md "Lane graph GeoJSON".
std::string lane_graph_geojson(const hdmap::Map& map);
// The same text written to `out` as it is made.
void write_lane_graph_geojson(const hdmap::Map& map, std::ostream& out);

}  // namespace host::lanelet
