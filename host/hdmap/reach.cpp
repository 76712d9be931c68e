// Reachability from up to 64 seed sets in one pass (reach.h).
#include "host/hdmap/reach.h"

#include <stdexcept>

#include "host/hdmap/map.h"

namespace host::hdmap {
namespace {

template <typename List>
LaneDigraph flat(std::size_t lanes, const List& list_of) {
    LaneDigraph g;
    g.begin.assign(lanes + 1, 0);
    for (std::size_t l = 0; l < lanes; ++l) {
        for (const auto s : list_of(l))
            if (s >= 0 && static_cast<std::size_t>(s) < lanes) g.to.push_back(static_cast<int32_t>(s));
        g.begin[l + 1] = static_cast<int32_t>(g.to.size());
    }
    return g;
}

}  // namespace

LaneDigraph lane_digraph(std::span<const std::vector<int32_t>> successors) {
    return flat(successors.size(), [&](std::size_t l) -> const std::vector<int32_t>& { return successors[l]; });
}

LaneDigraph lane_digraph(const Map& map) {
    return flat(map.lanes.size(), [&](std::size_t l) -> const std::vector<int>& { return map.lanes[l].successors; });
}

void reach_masks(const LaneDigraph& g, std::span<const std::vector<int32_t>> seeds, SeedMode mode,
                 std::vector<uint64_t>& masks) {
    if (seeds.size() > 64) throw std::invalid_argument("host::hdmap::reach_masks: more than 64 seed sets");
    const std::size_t n = g.lanes();
    masks.assign(n, 0);
    // pending[l]: bits that reached l and have not been passed on to its successors; l is on the stack while
    // pending. A lane is pushed at most once per bit, so a pass costs at most 64 visits of each lane (a few in
    // practice: the 64 sources' searches overlap).
    std::vector<uint64_t> pending(n, 0);
    std::vector<int32_t> stack;
    const auto reach = [&](int32_t l, uint64_t bits) {
        const auto u = static_cast<std::size_t>(l);
        const uint64_t fresh = bits & ~masks[u];
        if (!fresh) return;
        masks[u] |= fresh;
        if (!pending[u]) stack.push_back(l);
        pending[u] |= fresh;
    };
    for (std::size_t k = 0; k < seeds.size(); ++k)
        for (const int32_t s : seeds[k]) {
            if (s < 0 || static_cast<std::size_t>(s) >= n) continue;
            if (mode == SeedMode::kSeedsReached) {
                reach(s, uint64_t{1} << k);
                continue;
            }
            for (int32_t e = g.begin[static_cast<std::size_t>(s)]; e < g.begin[static_cast<std::size_t>(s) + 1]; ++e)
                reach(g.to[static_cast<std::size_t>(e)], uint64_t{1} << k);
        }
    while (!stack.empty()) {
        const int32_t l = stack.back();
        stack.pop_back();
        const uint64_t bits = pending[static_cast<std::size_t>(l)];
        pending[static_cast<std::size_t>(l)] = 0;
        for (int32_t e = g.begin[static_cast<std::size_t>(l)]; e < g.begin[static_cast<std::size_t>(l) + 1]; ++e)
            reach(g.to[static_cast<std::size_t>(e)], bits);
    }
}

}  // namespace host::hdmap
