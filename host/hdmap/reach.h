#pragma once
// Reachability along lane successors from many sources at once: the routing checks of host/eval and
// host/lanelet start a search at up to 1000 lanes, and one search per source over the whole graph made their
// cost grow with sources x lanes, through a cache miss per lane visited. Here 64 sources share one pass, each
// a bit of a per-lane mask, over successors stored flat (docs/design/hdmap.md "Reachability").
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace host::hdmap {

struct Map;

// Lane successors in one flat array: lane l's successors are to[begin[l] .. begin[l + 1]).
struct LaneDigraph {
    std::vector<int32_t> begin{0}, to;
    std::size_t lanes() const { return begin.size() - 1; }
};

// From per-lane successor lists, or from a map's lanes; successors that are not a lane of the graph are dropped.
LaneDigraph lane_digraph(std::span<const std::vector<int32_t>> successors);
LaneDigraph lane_digraph(const Map& map);

// Whether a seed lane counts as reached from itself: kSeedsReached (the lanes a route can start on and reach,
// host/lanelet's routes) or kAfterOneStep (lanes reached in one or more successor steps, a seed only through a
// cycle: host/eval's routing check).
enum class SeedMode { kSeedsReached, kAfterOneStep };

// masks[l] bit k is set where lane l is reached from any lane of seeds[k], for k < seeds.size() <= 64. Seeds that
// are not a lane of the graph are ignored. masks is resized to the graph's lanes and overwritten.
void reach_masks(const LaneDigraph& graph, std::span<const std::vector<int32_t>> seeds, SeedMode mode,
                 std::vector<uint64_t>& masks);

}  // namespace host::hdmap
