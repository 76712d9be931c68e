#pragma once
// The project's HD map model: lane boundaries as polylines in a region's local metric frame, their marking
// types mapped onto the paper's three lane classes, and lanes that reference their boundaries.
// Every reader (host/hdmap/io.h) produces this model; the rasterizer and the exports consume it.
// See docs/design/hdmap.md.
#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "host/geo/geo.h"

namespace host::hdmap {

// The root exception of the component: bad input, one line, naming the file and what is wrong.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// The marking (or edge) that bounds a lane, as the sources describe it.
enum class BoundaryType {
    kWhiteBroken,
    kWhiteSolid,
    kYellowSolid,
    kYellowBroken,
    kDoubleYellow,
    kNone,     // a virtual boundary: no paint, no edge (e.g. between lanes inside an intersection)
    kCurb,     // a physical road edge without paint (curb, road border, wall, guard rail)
    kUnknown,  // the source does not say
};

// The paper's three lane-image channels.
enum class LaneClass : int { kWhiteBroken = 0, kWhiteSolid = 1, kYellow = 2 };
constexpr int kNumLaneClasses = 3;

// The documented table (docs/design/hdmap.md "Type table"): white broken -> 0, white solid -> 1, every yellow
// marking -> 2; none, curb and unknown have no lane class (they are not painted lane lines).
std::optional<LaneClass> lane_class(BoundaryType type);

// Stable names used in GeoJSON and in messages: "white_broken", "white_solid", "yellow_solid", "yellow_broken",
// "double_yellow", "none", "curb", "unknown".
std::string_view to_string(BoundaryType type);
// Inverse of to_string; nullopt for an unknown name.
std::optional<BoundaryType> boundary_type_from_string(std::string_view name);
// "white", "yellow" or "" (none, curb, unknown).
std::string_view color_name(BoundaryType type);

struct Boundary {
    std::string source_id;  // the id in the source file (way id, lane id + side, ...)
    std::string road_id;    // the road it belongs to where the source says; "" otherwise
    BoundaryType type = BoundaryType::kUnknown;
    double confidence = 1.0;                    // 1 for surveyed maps; the mapper's confidence for its own maps
    std::vector<Eigen::Vector2d> points_local;  // metres in the map's local frame, in the source's order

    double length_m() const;
    std::optional<LaneClass> lane_class() const { return hdmap::lane_class(type); }
};

struct Lane {
    std::string source_id;
    std::string road_id;
    // The source's lane type verbatim (AV2 "VEHICLE"/"BIKE", Apollo "CITY_DRIVING", OpenDRIVE "driving"...).
    std::string kind;
    // Indices into Map::boundaries, ordered along the lane (a side has several boundaries where the marking
    // changes along it, e.g. OpenDRIVE roadMark records); empty where the source has none.
    std::vector<int> left;
    std::vector<int> right;
    // Indices into Map::lanes of the lanes that continue this one, where the source has them.
    std::vector<int> successors;
    bool is_intersection = false;
    // The lane's centre line in the local frame where the source has one (Apollo central_curve, Argoverse
    // centerline, OpenDRIVE lane centre); empty otherwise.
    std::vector<Eigen::Vector2d> centerline_local;
};

struct Map {
    // The local frame every point is in: kind "local-tm" centred on crs.origin (host::geo::LocalFrame).
    geo::Crs crs;
    // How the source file was georeferenced (for messages and docs), e.g. "AV2 city frame PIT (UTM 17N)".
    std::string source_crs;
    std::vector<Boundary> boundaries;
    std::vector<Lane> lanes;
    // Problems met in lenient mode (ReadOptions::lenient); empty in strict mode (a problem throws there).
    std::vector<std::string> problems;

    geo::LocalFrame frame() const { return geo::LocalFrame(crs.origin); }
    double total_boundary_length_m() const;
};

double polyline_length_m(const std::vector<Eigen::Vector2d>& points);

// Liang-Barsky: the part t0 <= t1 of [0, 1] over which a + t (b - a) lies in the box [lo, hi]; false when none
// does.
bool clip_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& lo,
                  const Eigen::Vector2d& hi, double& t0, double& t1);

// Merges boundaries that are the same polyline (point by point within tol_m, in the same or the reverse
// order) and have the same type: sources that store a boundary once per adjacent lane (Argoverse, Apollo)
// become one boundary referenced by both lanes. Lane references are remapped.
void merge_duplicate_boundaries(Map& map, double tol_m = 1e-3);

// Re-expresses every point of the map in the local frame centred on new_origin (through WGS84).
void reproject(Map& map, const geo::LatLon& new_origin);

// The WGS84 centre of the bounding box of the given points (a reader's default frame origin).
geo::LatLon bbox_centre(const std::vector<geo::LatLon>& points);

// At most `max` of the lanes (all when max <= 0 or there are no more), evenly spaced in their order: where route
// checks start on a large map (host/lanelet's score, host/eval's routing check), as a BFS per lane is quadratic.
std::vector<std::size_t> evenly_spaced_lanes(std::vector<std::size_t> lanes, int max);

}  // namespace host::hdmap
