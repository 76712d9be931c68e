#pragma once
// The SIO-Mapper "Mapper": many overlapping lane images -> one vector lane map (local metres).
//  1. lane points per image (lane_points.h);
//  2. clustering mapper: DBSCAN(cluster_min_pts, cluster_eps_m) over all points of one road: lanes as clusters;
//  3. graph mapper: DBSCAN(graph_min_pts, graph_eps_m) per image; each cluster an edge between its farthest
//     point pair; edges of different images merged when both vertices pair up within vertex_merge_m;
//  4. map merger: w(cluster, edge group) = points they share, maximised by max_weight_assignment;
//  5. lane geometry: each matched pair's shared points, then the points no lane covers yet, re-clustered (the
//     branches of merges and diverges, which clustering alone fuses into one lane), each fitted to an ordered,
//     smoothed, simplified polyline with a class by majority vote and a confidence;
//  6. lanes that continue one another (across road boundaries too) joined;
//  7. copies of one painted line (views of overlapping tiles) fused into one, spurs dropped.
// Every choice the paper leaves open is in docs/design/mapper.md.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "host/mapper/lane_points.h"
#include "host/mapper/polyline.h"

namespace host::mapper {

struct MapperConfig {
    float threshold = 0.5f;      // a pixel is a lane point when its best class probability reaches this
    double cluster_eps_m = 0.5;  // paper: DB(P, 6, 10), units unstated; docs/design/mapper.md
    int cluster_min_pts = 6;
    double graph_eps_m = 1.25;  // paper: DB(P_i, 4, 5): read as 5 px of 0.25 m
    int graph_min_pts = 4;
    double vertex_merge_m = 1.0;     // paper: edges merged when their vertices are within 1 m
    double cover_m = 0.5;            // a point this close to an existing lane is already mapped
    int max_branch_rounds = 3;       // rounds of re-clustering the points no lane covers,
    double branch_eps_m = 0.5;       // with this eps: branches part as soon as they are this far apart
    int min_lane_points = 20;        // a lane needs this many points ...
    double min_lane_length_m = 2.0;  // ... and this length
    double join_m = 1.5;             // lanes join when one's end lies this close to the other
    double join_angle_rad = 0.5;     // and their directions there agree within this
    double kink_window_m = 1.5;      // a fitted lane is cut where its direction this far before and after a vertex
    double kink_turn_rad = 0.6;      // differs by more than this (crossings); 0 keeps lanes whole
    AcrossOptions across;            // and where it runs across the lines of its own points (polyline.h)
    // Fusion of the copies of one line (lane_fusion.cpp; docs/design/mapper.md "Fusion"): stretches of lines that
    // run beside a better-supported line within fuse_m, parallel within fuse_angle_rad, are views of it and are
    // averaged into it; 0 turns fusion off (the paper's map, copies and all). 1.2 m: below the narrowest real lane
    // (a bike lane), wide enough for the copies real imagery gives (docs/design/mapper.md "Why 1.2 m").
    double fuse_m = 1.2;
    double fuse_angle_rad = 0.35;
    double fuse_step_m = 0.5;          // lines are compared sample by sample this far apart
    double fuse_min_piece_m = 1.0;     // a stretch beside nothing shorter than this is dropped with its copy
    double fuse_short_m = 15.0;        // a line shorter than this is fused
    double fuse_short_radius_m = 1.5;  // within this of a longer line
    double fuse_depart_m = 3.0;        // a lane that leaves a line sideways for this long is a branch, and
    double fuse_root_m = 2.0;          // this much of it beside the line is its root, not a view of the line,
    double fuse_root_lateral_m = 0.6;  // and so is the rest of it farther than this from the line, if that ends
    double fuse_root_slant_m = 8.0;    // within this (a slant; longer: a copy beside the line that turns away)
    // A lane with a root at both ends of its stretch beside a line (it comes in from the side and leaves again) is
    // cut there: the roots are drawn by nobody (1), or kept with the lane as one-sided roots are (0).
    int fuse_cut_crossings = 1;
    double min_line_length_m = 6.0;  // final lines shorter than this (spurs, specks) are dropped; 0 keeps all
    // Gaps in one line (lane_bridge.cpp): pieces of one class whose ends face each other across at most bridge_m,
    // pointing at each other within bridge_angle_rad, each one's extension within bridge_lateral_m (+5 % of the
    // gap) of the other's end, are one line. 0 turns bridging off.
    double bridge_m = 8.0;
    double bridge_angle_rad = 0.3;
    double bridge_lateral_m = 0.5;
    // 0: a caller that knows the roads (the pipeline) refuses bridges across another road's mouth, where the paint
    // stops (tools/pipeline build_lane_map); 1: bridged there too.
    int bridge_road_mouths = 0;
    PolylineOptions polyline;
    int threads = 2;
};

struct MappedLane {
    std::vector<Eigen::Vector2d> points_local;  // ordered polyline, metres
    int lane_class = 0;                         // LaneClass by majority vote of its points
    double confidence = 0.0;                    // mean class probability x majority share, in [0, 1]
    int64_t road_id = 0;                        // the road of its first piece
    std::vector<int64_t> road_ids;              // every road it spans (joined lanes span several)
    size_t n_points = 0;                        // lane points that support it
};

// Throws host::mapper::Error naming the first setting out of range: lengths finite in [0, 10 km] (DBSCAN's eps
// and the polyline's voxel and bin at least 1 mm, the fusion step in [1 cm, 100 m]: a smaller step made the
// fusion's sample counts unbounded), angles in [0, pi], min_pts in [1, 10^6], threads in [1, 256], the threshold
// in [0, 1]. map_road and finish_lanes check it; settings come from the command line (`run --mapper`).
void check_config(const MapperConfig& config);

// The whole mapper over lane images of any number of roads (grouped by LaneImage::road_id):
// finish_lanes(map_roads(images)).
std::vector<MappedLane> build_map(std::span<const LaneImage> images, const MapperConfig& config = {});

// Every road's lanes, roads in increasing road_id, not yet joined. Roads are independent, so the lanes of a
// set of roads mapped in parts (shards), concatenated in road_id order and joined, equal build_map's.
// points_out (optional): the number of lane points the images gave (the mapper's input, for points/s).
std::vector<MappedLane> map_roads(std::span<const LaneImage> images, const MapperConfig& config = {},
                                  size_t* points_out = nullptr);

// One road's lanes from its points (all from images of that road; LanePoint::image indexes the images).
std::vector<MappedLane> map_road(const std::vector<LanePoint>& points, int64_t road_id, const MapperConfig& config);

// The per-road lanes made into the map's lines: joined, copies of one line fused (fuse_lanes), joined again
// (fusion leaves pieces that continue one another), gaps bridged (bridge_gaps), spurs shorter than
// min_line_length_m dropped. With fuse_m = 0 only the join: the paper's map.
// A bridge the caller may refuse: from end `from` of lane a to end `to` of lane b (the pipeline refuses gaps that
// cross another road's carriageway: the mouth of a side road, where the paint stops). Empty: every bridge.
using BridgeFilter = std::function<bool(const Eigen::Vector2d& from, const Eigen::Vector2d& to, const MappedLane& a,
                                        const MappedLane& b)>;

std::vector<MappedLane> finish_lanes(std::vector<MappedLane> road_lanes, const MapperConfig& config,
                                     const BridgeFilter& allow_bridge = {});

// Joins pieces of one class whose ends face each other across a gap (see MapperConfig::bridge_m); exposed for
// tests.
std::vector<MappedLane> bridge_gaps(std::vector<MappedLane> lanes, const MapperConfig& config,
                                    const BridgeFilter& allow_bridge = {});

// Fuses the copies of each line into one line at their support-weighted mean position; exposed for tests.
std::vector<MappedLane> fuse_lanes(std::vector<MappedLane> lanes, const MapperConfig& config);

// Joins lanes whose ends continue one another; exposed for tests.
std::vector<MappedLane> join_lanes(std::vector<MappedLane> lanes, const MapperConfig& config);

// One join of join_lanes: a's points (la, a's line in the chosen direction) then lb's beyond arc length
// arc_b + 0.25 m; class of the better-supported lane, point-weighted confidence, both lanes' roads. Exposed for tests.
MappedLane concatenate_lanes(const MappedLane& a, const MappedLane& b, const std::vector<Eigen::Vector2d>& la,
                             const std::vector<Eigen::Vector2d>& lb, double arc_b);

}  // namespace host::mapper
