#pragma once
// Lane-graph metrics of a constructed map against a ground truth, both read as graphs of lane centre lines:
// the GEO and TOPO precision / recall / F1 of the UrbanLaneGraph benchmark (its evaluator's geotopo.py, itself
// from the LaneExtraction work on the aerial-lanes tiles), re-stated in metres, and a routing check (is every
// ground-truth route also a route of the constructed map?). Definitions, parameter values and how they map to
// the reference's pixels: docs/METRICS.md "Lane-graph metrics".
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/map.h"

namespace host::eval {

struct LaneGraphOptions {
    // The reference works in pixels of 0.125 m/px tiles (aerial-lanes, 4096 px): nodes every 2 px, a match
    // radius of 8 px, TOPO sub-graphs of 400 px of path. These defaults are those at 0.125 m/px;
    // from_pixels() gives them at another ground sample distance (UrbanLaneGraph crops: ~0.15 m/px).
    double node_step_m = 0.25;    // a lane of length L gets max(1, round(L / step)) equal pieces
    double match_radius_m = 1.0;  // nodes closer than this (strictly) may match
    double topo_budget_m = 50.0;  // a TOPO sub-graph: the nodes within this path length of its seed
    int topo_seed_stride = 10;    // every stride-th matched pair (in matching order) seeds a sub-graph
    bool topo_directed = false;   // false as the reference: sub-graphs grow both ways along the lanes
    int threads = 0;              // TOPO's seeds on up to this many threads (0: the machine's, at most 8); the
                                  // figures do not depend on it
    double joint_merge_m = 0.05;  // a lane end this close to its successor's start is one node with it
    // A ground-truth lane has a constructed counterpart when at least this share of its nodes has a
    // constructed node within match_radius_m running the same way.
    double route_min_coverage = 0.5;
    int64_t max_route_pairs = 10000;  // ground-truth route pairs checked; a larger set is sampled
    int max_route_sources = 1000;     // pairs start at this many ground-truth lanes at most, evenly spaced (0: all)
    uint64_t route_seed = 1;          // the sampling's seed (deterministic, portable)

    // The reference's pixel parameters (2, 8, 400 px) at m_per_px metres per pixel; the rest as above.
    static LaneGraphOptions from_pixels(double m_per_px);
};

// Throws host::eval::Error naming the bad field.
void validate(const LaneGraphOptions& options);

// A lane map densified into a graph of nodes every ~node_step_m along every lane's centre line. A lane's own
// nodes are numbered consecutively; its last node is merged with its successors' first nodes where they lie within
// joint_merge_m (otherwise a straight edge joins them). Edges point in the direction of travel.
struct LaneNodeGraph {
    struct Edge {
        int32_t from = 0, to = 0;
        double length_m = 0.0;
    };
    std::vector<Eigen::Vector2d> points_local;
    std::vector<Edge> edges;
    // lane_nodes[l]: the nodes of lane l in order along it (a merged joint node is listed by every lane it
    // ends or starts); empty for a lane without geometry.
    std::vector<std::vector<int32_t>> lane_nodes;
    // successors[l]: as hdmap::Lane::successors, out-of-range indices dropped.
    std::vector<std::vector<int32_t>> successors;
};

// The centre line of every lane: Lane::centerline_local where it has >= 2 distinct points, else the mid-line
// of its left and right boundaries (mid_line), turned round where the lane's links say it runs the other way
// (the end nearer its successors is its end, the end nearer its predecessors its start; a majority of its
// links decides, mid_line's handedness on a tie); else empty (no node; its links still carry routes).
std::vector<std::vector<Eigen::Vector2d>> lane_centerlines(const hdmap::Map& map);

// The mid-line of two boundaries: both resampled at the same arc-length fractions (about every 0.5 m of the
// longer one) and averaged point by point, as Argoverse's compute_midpoint_line. The right boundary is first
// reversed if that brings its ends nearer the left's; the result runs so that `left` lies on its left (the
// lane's direction of travel when left / right are the lane's sides). Empty if either has < 2 points.
std::vector<Eigen::Vector2d> mid_line(const std::vector<Eigen::Vector2d>& left,
                                      const std::vector<Eigen::Vector2d>& right);

// Throws host::eval::Error on a non-finite point or bad options.
LaneNodeGraph lane_node_graph(const hdmap::Map& map, const LaneGraphOptions& options);

// Pairs (a, b) of points of the two sets closer than radius_m (strictly), with their squared distance, sorted
// by (squared distance, a, b): the order in which the greedy matching takes them. Found through a grid of
// radius-sized cells (3 x 3 neighbourhood); the tests compare it with all pairs.
struct NodePair {
    int32_t a = 0, b = 0;
    double distance2_m2 = 0.0;
};
std::vector<NodePair> node_pairs_within(std::span<const Eigen::Vector2d> a, std::span<const Eigen::Vector2d> b,
                                        double radius_m);

// The reference's one-to-one matching: pairs in the order above, each taken unless one of its nodes is taken.
// Returns the taken pairs in that order.
std::vector<NodePair> greedy_match(std::span<const NodePair> sorted_pairs, size_t size_a, size_t size_b);

// Nodes whose shortest path from `seed` is at most budget_m (following edge directions, or both ways when
// !directed), sorted by index.
std::vector<int32_t> nodes_within_path(const LaneNodeGraph& graph, int32_t seed, double budget_m, bool directed);

struct PrecisionRecall {
    double precision = 0.0;  // NaN when undefined
    double recall = 0.0;
    // 2 P R / (P + R); an undefined side counts as 0; 0 when P + R = 0; NaN when both are undefined.
    double f1() const;
};

struct RoutingMetrics {
    int64_t ground_truth_pairs = 0;            // ordered pairs (a, b), a != b, both with geometry, b reachable from a
    int64_t checked_pairs = 0;                 // all of them, or max_route_pairs sampled
    int64_t mapped_pairs = 0;                  // of those, both lanes have a corresponding constructed lane
    int64_t connected_pairs = 0;               // of those, the constructed lanes are connected by a route
    int64_t ground_truth_lanes = 0;            // ground-truth lanes with geometry
    int64_t mapped_lanes = 0;                  // of which with a corresponding constructed lane
    double connected_share() const;            // connected / checked (NaN when no pair)
    double connected_of_mapped_share() const;  // connected / mapped
};

struct LaneGraphMetrics {
    int64_t constructed_nodes = 0;
    int64_t ground_truth_nodes = 0;
    int64_t matched_nodes = 0;
    PrecisionRecall geo;  // matched / constructed nodes, matched / ground-truth nodes
    int64_t topo_seeds = 0;
    PrecisionRecall topo_mean;  // the mean sub-graph precision and recall over the seeds (NaN without seeds)
    PrecisionRecall topo;       // geo x topo_mean, as the reference
    RoutingMetrics routing;
    // The same check the other way round: constructed lane pairs joined by a route, and whether their ground-truth
    // counterparts are joined too. Its connected_share is the routes' precision (false connections lower it;
    // routing's share is the recall, which they raise). "ground_truth" fields there count constructed lanes.
    RoutingMetrics routing_reverse;
};

// Both maps in the same local frame. Throws host::eval::Error on bad options or a non-finite point.
LaneGraphMetrics lane_graph_metrics(const hdmap::Map& constructed, const hdmap::Map& ground_truth,
                                    const LaneGraphOptions& options = {});

// The lanes of a directed centre-line graph (aerial-lanes): maximal chains of edges of one kind through nodes
// with one edge in and one out; "link" chains are intersection lanes (kind "link", else "way"); a lane's
// successors are the lanes starting at its last node. hdmap::aerial_lanes_map keeps only the way chains and no
// successors; this keeps the whole graph.
std::vector<hdmap::Lane> lanes_from_graph(const hdmap::LaneGraph& graph);

// The tile's lane graph as a Map in aerial_lanes_map's frame (lanes only, no boundaries).
hdmap::Map aerial_lane_graph_map(const hdmap::AerialLanesTile& tile);

}  // namespace host::eval
