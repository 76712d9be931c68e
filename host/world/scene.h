#pragma once
// The synthetic world around an HD map: every object the aerial renderer paints, placed once per map from a
// seed, in the map's local frame (metres, x east, y north). See docs/design/world.md "Scene".
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "host/hdmap/map.h"
#include "host/world/polyline.h"
#include "host/world/rng.h"

namespace host::world {

using Polygon = std::vector<Eigen::Vector2d>;

// What a scene contains and how dense; every value has a documented default (docs/design/world.md).
struct SceneConfig {
    std::uint64_t seed = 1;
    // Road surface: each lane's polygon between its left and right boundaries, plus this buffer around every
    // painted boundary and curb (so paint always lies on asphalt, also for maps without lanes).
    double boundary_buffer_m = 0.6;
    // Gaps in the surface narrower than this (m) are asphalt too: the renderer closes the road coverage with a
    // disc of this diameter. Maps whose neighbouring lanes have boundaries of their own (Argoverse 2: a bike
    // lane's right edge and the next lane's left edge are separate lines) leave slivers between the lane
    // polygons, which were drawn as kerb and sidewalk - a bright unlabelled line inside the road (Austin: ~1 %
    // of the road area, along most of its street). 0 turns the closing off (the renders the shipped model was
    // trained on, docs/MODEL.md "Diagnosis (session 9)").
    double surface_gap_close_m = 1.0;
    // Lane-line paint.
    double paint_width_min_m = 0.10, paint_width_max_m = 0.20;
    double dash_jitter = 0.12;         // relative variation of each road's dash and gap lengths
    double paint_strength_min = 0.55;  // faded lines; 1 = fresh paint
    double missing_dash_prob = 0.04;   // dashes (or 8 m solid pieces) left out entirely
    // Distractors (never lane lines; kept >= distractor_clearance_m from every labelled boundary).
    double stop_line_prob = 0.6, crosswalk_prob = 0.4, arrow_prob = 0.45, text_prob = 0.2;
    double distractor_clearance_m = 0.75;  // 3 px at 0.25 m/px: anti-aliased edges spread ~2 px
    // Objects.
    double vehicles_per_km_lane = 14.0;
    // Lanes of these kinds (hdmap::Lane::kind, as each format names bike lanes: Argoverse 2 BIKE, OpenDRIVE and
    // the towns biking, Apollo BIKING, Lanelet2 bicycle_lane) get no vehicles: a car drawn on a 1.5 m bike lane
    // covers both of its lines, and cars do not stand in cycle tracks. Empty: every lane gets traffic (the
    // renders the shipped model was trained on, until session 12; `--vehicles-on-bike-lanes`).
    std::vector<std::string> vehicle_free_lane_kinds{"BIKE", "biking", "BIKING", "bicycle_lane"};
    double trees_per_km_road = 45.0;
    double buildings_per_km_road = 40.0;
    double overpass_prob = 0.6;  // probability of one overpass band over the map
    double patches_per_km_lane = 25.0, cracks_per_km_lane = 25.0;
};

struct PaintStroke {  // a dash, or a piece of a solid line: a polyline of a given width
    Polyline points;
    double width_m = 0.15;
    bool yellow = false;
    float strength = 1.0f;  // 0..1, worn paint is fainter
};
struct PaintPolygon {  // a distractor: stop line, zebra stripe, arrow, text stroke
    Polygon points;
    bool yellow = false;
    float strength = 1.0f;
};
struct Vehicle {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double heading_rad = 0.0, length_m = 4.5, width_m = 1.8, height_m = 1.5;
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();  // body colour, 0..255
    int kind = 0;                                   // 0 car, 1 van, 2 truck
};
struct Tree {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double radius_m = 3.0, height_m = 8.0;
    std::uint32_t shape_seed = 0;  // irregular outline and lumps
    Eigen::Vector3f rgb = Eigen::Vector3f::Zero();
};
struct Building {
    Polygon footprint;  // convex (a rectangle), counter-clockwise
    double height_m = 8.0;
    Eigen::Vector3f roof_rgb = Eigen::Vector3f::Zero();
    int roof_style = 0;  // 0 flat with parapet, 1 gabled (ridge line)
};
struct Overpass {
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  // centre line ends
    double width_m = 12.0, height_m = 6.5;
};
struct Patch {  // repaired asphalt, utility trench, manhole: a brightness change of the road surface
    Polygon points;
    float gain = 1.0f;
};

// The visual style of a region (the same for every tile of it).
struct Style {
    Eigen::Vector3f asphalt{96, 98, 100}, asphalt_old{120, 118, 112};
    Eigen::Vector3f grass{78, 96, 58}, soil{136, 124, 98};
    Eigen::Vector3f sidewalk{168, 166, 160}, kerb{190, 188, 182};
    Eigen::Vector3f white{226, 228, 224}, yellow{214, 178, 70};
    double sidewalk_width_m = 2.5, kerb_width_m = 0.3;
    double sun_azimuth_rad = 2.4, sun_elevation_rad = 0.9;   // shadows fall opposite the sun
    Eigen::Vector2d lean_m_per_m = Eigen::Vector2d::Zero();  // off-nadir view: roof shift per metre of height
    double shadow_darkness = 0.5;
    double grass_share = 0.6;  // how much of the open ground is green
};

// A uniform grid over item bounding boxes: which items may touch a query box. Sparse: only occupied cells are
// kept, so a query costs the same in a 100 m town and a 300 km region.
class BoxGrid {
public:
    BoxGrid() = default;
    BoxGrid(const std::vector<Eigen::Vector2d>& lo, const std::vector<Eigen::Vector2d>& hi, double cell_m = 32.0);
    // Indices of the items whose box meets [lo, hi], sorted, each once.
    void query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::vector<int>& out) const;

private:
    struct CellRange {
        std::int64_t x0, y0, x1, y1;
    };
    CellRange cells_of(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
    static std::uint64_t key(std::int64_t x, std::int64_t y);

    double cell_m_ = 32.0;
    std::vector<std::uint64_t> keys_;  // occupied cells, sorted
    std::vector<int> start_, items_;   // items of keys_[c]: items_[start_[c] .. start_[c + 1])
    std::vector<int> oversize_;        // items over too many cells to list: every query checks them
    std::vector<Eigen::Vector2d> lo_, hi_;
};

struct Scene {
    Style style;
    double surface_gap_close_m = 0;         // SceneConfig's, for the renderer
    std::vector<Polygon> road_polygons;     // filled asphalt
    std::vector<PaintStroke> road_strokes;  // asphalt bands (width in PaintStroke::width_m) around boundaries
    std::vector<PaintStroke> lane_paint;    // lane lines: exactly the labelled boundaries (and their wear)
    std::vector<PaintPolygon> distractors;  // painted marks that are not lane lines
    std::vector<PaintStroke> wheel_tracks;  // darker bands along lane centres
    std::vector<Polyline> cracks;
    std::vector<Patch> patches;
    std::vector<Vehicle> vehicles;
    std::vector<Tree> trees;
    std::vector<Building> buildings;
    std::vector<Overpass> overpasses;
    Eigen::Vector2d lo_local = Eigen::Vector2d::Zero(), hi_local = Eigen::Vector2d::Zero();  // extent of the map

    // Spatial indices, one per list above (built by build_scene).
    BoxGrid road_index, stroke_index, paint_index, distractor_index, track_index, crack_index, patch_index,
        vehicle_index, tree_index, building_index;
};

// Places the scene around a map. extra_surface: more asphalt (junction pads, turning circles) where the map's
// lanes do not cover the whole carriageway. Deterministic for config.seed.
Scene build_scene(const hdmap::Map& map, const SceneConfig& config, const std::vector<Polygon>& extra_surface = {});

// The lane polygons of a map (left chain + reversed right chain), as build_scene uses them.
std::vector<Polygon> lane_polygons(const hdmap::Map& map);
// The centre line of each lane (Lane::centerline_local, else the mid-line of its left and right chains); empty
// for a lane without both sides. Oriented along the lane.
std::vector<Polyline> lane_centrelines(const hdmap::Map& map);

}  // namespace host::world
