#pragma once
// OpenStreetMap roads: reading .osm / .osm.pbf / .osm.bz2 (libosmium, only inside host/osm) and the road graph.
// See docs/design/inputs-osm-tiling.md "OSM roads".
#include "host/geo/geo.h"

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace host::osm {

// The root exception of host/osm. Messages are one line and start with the file name.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Traffic direction of a way relative to the order of its nodes.
enum class Oneway {
    kNo,          // two-way (oneway=no/false/0, or absent without an implying tag)
    kForward,     // oneway=yes/true/1, or implied by highway=motorway/motorway_link or junction=roundabout/circular
    kBackward,    // oneway=-1/reverse: traffic runs against the node order
    kReversible,  // oneway=reversible/alternating: direction changes with time
};

// One OSM way kept as a drivable road.
struct Road {
    std::int64_t way_id = 0;
    std::string highway;  // the class, e.g. "primary", "motorway_link"
    std::string name;     // empty when the way has no name tag
    std::optional<int> lanes;
    std::optional<int> lanes_forward;
    std::optional<int> lanes_backward;
    Oneway oneway = Oneway::kNo;
    std::optional<double> width_m;  // the `width` tag (carriageway width), metres
    std::string turn_lanes;         // `turn:lanes` verbatim ("left|through|through;right"), "" if absent
    std::string turn_lanes_forward, turn_lanes_backward;  // `turn:lanes:forward` / `:backward` verbatim
    bool bridge = false;                                  // `bridge` other than "no": still a road (imaged from above)
    bool tunnel = false;                 // `tunnel` other than "no" (incl. building_passage): not imaged
    int layer = 0;                       // `layer`, -5..5
    bool roundabout = false;             // `junction=roundabout` or `circular`: a ring, one-way unless tagged
    std::vector<std::int64_t> node_ids;  // in way order, consecutive duplicates removed
    std::vector<geo::LatLon> geometry;   // one per node id
};

// A tag value that could not be understood, or a data defect, found while reading in lenient mode.
struct Problem {
    std::int64_t way_id = 0;
    std::string key;    // the tag key ("lanes"), or "node" for a missing node location
    std::string value;  // the offending value
    std::string what;   // one-line description
};

// An axis-aligned WGS84 box (degrees). Does not handle boxes across the antimeridian.
struct BBox {
    double min_lat_deg = 0.0, min_lon_deg = 0.0, max_lat_deg = 0.0, max_lon_deg = 0.0;
    bool contains(const geo::LatLon& p) const {
        return p.lat_deg >= min_lat_deg && p.lat_deg <= max_lat_deg && p.lon_deg >= min_lon_deg &&
               p.lon_deg <= max_lon_deg;
    }
};

// A simple polygon in WGS84 degrees (the ring need not be closed). Even-odd rule in the lat/lon plane, which is
// exact enough for regions of a few tens of kilometres away from the poles and the antimeridian.
struct Polygon {
    std::vector<geo::LatLon> ring;
    bool contains(const geo::LatLon& p) const;
};

// The highway classes kept by default: the drivable road network a lane map covers.
std::vector<std::string> default_highway_classes();
// The classes the paper used ("primary, secondary, residential, tertiary, trunk").
std::vector<std::string> paper_highway_classes();

struct ReadOptions {
    std::vector<std::string> highway_classes = default_highway_classes();
    // An area filter. A way is cut to the maximal runs of consecutive nodes inside the area; each run of at
    // least 2 nodes becomes one Road (with the same way_id), so tiles are never placed far outside the area.
    std::optional<BBox> bbox;
    std::optional<Polygon> polygon;
    // true: ways tagged tunnel (other than tunnel=no), out of sight from above, are skipped and counted in
    // RoadSet::skipped (`sio-mapper run` does so); false reads them like any road (Road::tunnel set).
    bool skip_tunnels = false;
    // false (default): a malformed tag value or a way node without a location throws Error.
    // true: the value is treated as absent (the node dropped) and a Problem is recorded instead.
    bool lenient = false;
};

struct RoadSet {
    std::string file;
    std::vector<Road> roads;        // in file order of the ways
    std::vector<Problem> problems;  // empty unless ReadOptions::lenient
    // Highway ways not kept, by reason: "highway=<class>" for classes not mapped, "tunnel", "area" (a square
    // drawn as a closed highway), "outside the area filter".
    std::map<std::string, size_t> skipped;
};

// Reads the roads of a .osm, .osm.pbf or .osm.bz2 file (format from the suffix, as libosmium detects it).
// Throws Error for a missing, unreadable, truncated or corrupt file, and for a file with no kept roads.
RoadSet read_roads(const std::string& path, const ReadOptions& options = {});

// Parses the tags of a way into `road` (the tag parsing read_roads uses; exposed for tests).
// `tags` are (key, value) pairs. Malformed values are appended to `problems` and left unset.
struct Tag {
    std::string key, value;
};
void parse_road_tags(const std::vector<Tag>& tags, Road& road, std::vector<Problem>& problems);

// The geodesic length of a road's geometry, metres.
double length_m(const std::vector<geo::LatLon>& geometry);

// The road graph: ways split at junctions. A vertex is every node that ends a road or is shared by two or more
// roads (or appears twice in one road, as in a loop). An edge is the stretch of one road between two
// consecutive vertices along it.
struct Vertex {
    std::int64_t node_id = 0;
    geo::LatLon position;
    int degree = 0;  // the number of edge ends at this vertex
};
struct Edge {
    std::size_t road = 0;          // index into RoadGraph::roads
    std::size_t from = 0, to = 0;  // indices into RoadGraph::vertices, in road node order
    std::vector<std::int64_t> node_ids;
    std::vector<geo::LatLon> geometry;
};
struct RoadGraph {
    std::vector<Road> roads;
    std::vector<Vertex> vertices;  // sorted by node_id
    std::vector<Edge> edges;       // by road, then along it
    // The index of the vertex with this node id, if it is one.
    std::optional<std::size_t> find_vertex(std::int64_t node_id) const;
};
RoadGraph build_road_graph(std::vector<Road> roads);

}  // namespace host::osm
