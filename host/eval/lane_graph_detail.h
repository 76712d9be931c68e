#pragma once
// The pieces of lane_graph_metrics shared between its source files (not part of the public API).
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "host/eval/lane_graph.h"

namespace host::eval::detail {

// Shortest-path balls around seed nodes, for many seeds of one graph: the adjacency is built once and the
// Dijkstra buffers are reused (reset through the list of touched nodes, not the whole graph). A copy shares the
// adjacency and has its own buffers (one per thread).
class PathBall {
public:
    PathBall(const LaneNodeGraph& graph, bool directed);
    // The nodes within budget_m of seed (seed first, the rest in no set order).
    const std::vector<int32_t>& within(int32_t seed, double budget_m);

private:
    struct Adjacency {
        std::vector<int32_t> begin;  // CSR: neighbours of node v are to[begin[v] .. begin[v + 1])
        std::vector<int32_t> to;
        std::vector<double> length_m;
    };
    std::shared_ptr<const Adjacency> adj_;
    std::vector<double> dist_m_;                    // +inf where untouched
    std::vector<int32_t> touched_;                  // the nodes with a distance: the ball
    std::vector<std::pair<double, int32_t>> heap_;  // branch nodes to go on from (a min-heap)
};

struct GeoTopo {
    std::vector<NodePair> pairs;    // every (constructed, ground-truth) node pair within the radius, in order
    std::vector<NodePair> matches;  // the greedy GEO matching, in matching order
    LaneGraphMetrics metrics;       // node counts, geo, topo_seeds, topo_mean, topo (routing left empty)
};

GeoTopo geo_topo(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth, const LaneGraphOptions& options);

// The constructed lane that corresponds to a ground-truth lane: of the constructed lanes with a node within
// the match radius of the ground-truth lane's nodes and running the same way there (within 90 degrees), the
// one near the most of them (then: the smaller sum of distances, the lower index); lane -1 when none. position:
// the mean index, along that lane, of its nearest nodes (orders two ground-truth lanes on one constructed lane).
// A lane of which less than min_coverage of the nodes have such a node (of any lane) has none.
// Not the one-to-one GEO partners: in junctions lanes overlap within the radius for metres, and the one-to-one
// matching hands such stretches to whichever lane is a few centimetres nearer (docs/design/eval.md).
struct LaneCorrespondence {
    int32_t lane = -1;
    double position = 0.0;
};
// swapped: geo's pairs read with a and b exchanged (geo was made with the two graphs the other way round).
std::vector<LaneCorrespondence> corresponding_lanes(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth,
                                                    const GeoTopo& geo, double min_coverage, bool swapped = false);

// The routing check on the GEO matching (swapped as above).
RoutingMetrics routing(const LaneNodeGraph& constructed, const LaneNodeGraph& ground_truth, const GeoTopo& geo,
                       const LaneGraphOptions& options, bool swapped = false);

}  // namespace host::eval::detail
