#pragma once
// Road centre lines derived from a lane graph: what OSM would map for a set of directed lane centre lines.
// The prior for the real aerial-lanes tiles (which have no OSM here) and for the real HD maps in datasets.
// See docs/design/world.md "Roads from lanes".
#include <vector>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/map.h"
#include "host/world/road.h"

namespace host::world {

struct LaneRoadsConfig {
    double sample_step_m = 2.0;   // spacing of the cross-section probes along each lane chain
    double min_gap_m = 1.5;       // neighbours closer than this are the same lane drawn twice
    double max_gap_m = 5.5;       // farther: no adjacent lane (a median, a kerb)
    double max_angle_deg = 30.0;  // neighbours run (anti)parallel within this angle
    double min_road_m = 10.0;     // shorter pieces are dropped
    double extend_ends_m = 8.0;   // chain ends reach this far on into the intersection (OSM meets there)
    // Hop only across neighbours running the same way: every carriageway (one direction of travel) becomes a
    // one-way road of its own, centred on its lanes, as OSM maps a road with two one-way ways (osm_offsets.h).
    bool same_direction_only = false;
};

// The cross-section of every lane chain ("way" edges; "link" edges inside intersections are skipped): its
// neighbours hop by hop left and right. The chain with the lowest index in a cross-section emits the road
// point: the middle between the outermost lane centres, with the lane counts in its direction and against it.
std::vector<CentrelineRoad> roads_from_lane_graph(const hdmap::LaneGraph& graph, const LaneRoadsConfig& config = {});

// Where derived roads meet, as OSM joins its ways at shared nodes (docs/design/world.md "Junctions of derived
// roads"): without them a lane-level prior has no junctions, so no junction lanelets and no routes across one.
struct RoadJunctionConfig {
    double link_m = 12.0;          // ends with a node of one set of connected link lanes this close share a junction,
    double junction_m = 25.0;      // if this close to each other (single linkage)
    double continuation_m = 5.0;   // ends this close that run on from each other continue one road (lane count
    double continuation_deg = 30;  // changes): within this angle of opposite directions, and no more than
    double continuation_lateral_m = 2.0;  // this beside each other (an added lane moves the centre half a lane)
};

struct DerivedRoads {
    std::vector<CentrelineRoad> roads;
    std::vector<Eigen::Vector2d> junctions;  // the roads' from_junction / to_junction index these
    std::size_t from_lanes = 0;              // roads[0, from_lanes) come from `lanes`, the rest from `extra`
};

// roads_from_lane_graph of `lanes` and then of `extra` (e.g. lone_line_graph; may be empty), joined at junctions:
// ends near one set of connected link lanes of `lanes` (one intersection's lanes) meet where their roads would
// cross (the end's 8 m reach into the intersection is replaced by the way there), and pieces of one road split
// where the lane count changes meet where they split. A road never joins one junction with both ends.
DerivedRoads derive_road_network(const hdmap::LaneGraph& lanes, const hdmap::LaneGraph& extra,
                                 const LaneRoadsConfig& config = {}, const RoadJunctionConfig& junctions = {});

// The lane graph of an HD map (lane centre lines; successors joined; junction lanes as links).
hdmap::LaneGraph lane_graph_of(const hdmap::Map& map);

// The painted boundaries that bound no lane (Lanelet2 maps draw whole junctions that way: 1.3 km of Karlsruhe's
// 4.1 km of lines), each as one chain of "way" edges in its own drawing direction, so that roads_from_lane_graph
// puts a road where such lines run side by side, as OSM would map one there. Used by `sio-world osm-prior`;
// training datasets keep the lanes-only prior they were written with.
hdmap::LaneGraph lone_line_graph(const hdmap::Map& map);

}  // namespace host::world
