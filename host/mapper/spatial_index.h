#pragma once
// Spatial indexes that turn the mapper's all-pairs searches (edge merging, coverage, lane joining) into
// near-neighbour look-ups. They only narrow the candidates: the exact tests of the brute-force loops decide,
// in the same order, so the mapper's output is unchanged (tests/host/mapper/spatial_index_test.cpp).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace host::mapper {

// Polylines in local metres, their segments bucketed by square cells: a segment is listed in every cell that
// meets its Minkowski sum with a square of half-side radius_m (plus 10 um of slack for rounding), so a point
// within radius_m of a segment finds it in the one cell the point lies in: one look-up per query.
class SegmentGrid {
public:
    struct Entry {
        uint32_t line = 0;     // the caller's id of the polyline
        uint32_t segment = 0;  // joins vertices segment and segment + 1 (a one-vertex line: the vertex)
    };
    explicit SegmentGrid(double radius_m);
    // Adds a polyline under the caller's id, each id once (ids need not be dense or ordered; an empty line is
    // ignored).
    void add(uint32_t line, std::span<const Eigen::Vector2d> points);
    // Buckets the polyline without keeping its points: near() lists the line once in each cell that one of its
    // segments reaches (Entry::segment 0), any_within() does not see it. For callers that want the lines near a
    // point, not their segments (a lane's consecutive segments list it ~5 times per cell otherwise). An id may be
    // given several times (more pieces of one line; a cell may then list it once per piece).
    void add_line_cells(uint32_t line, std::span<const Eigen::Vector2d> points);
    // The entries that may lie within radius_m of p (a superset).
    std::span<const Entry> near(const Eigen::Vector2d& p) const;
    // Exactly: distance_to_polyline(line, p) <= radius_m for some added line, with the same arithmetic.
    bool any_within(const Eigen::Vector2d& p) const;
    double radius_m() const { return radius_m_; }

private:
    int64_t cell(double v) const;
    static uint64_t key(int64_t cx, int64_t cy);
    void insert(uint32_t line, uint32_t segment, const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                bool once_per_cell = false);
    double radius_m_, reach_m_, side_m_;
    std::unordered_map<uint64_t, std::vector<Entry>> cells_;
    std::unordered_map<uint32_t, std::vector<Eigen::Vector2d>> lines_;
};

namespace detail {

// The ends of one graph-mapper edge and the lane image it came from.
struct EdgeEnds {
    Eigen::Vector2d a, b;
    int32_t image = 0;
};

// Edges of different images are one lane piece when both vertices pair up within merge_m (either
// orientation); groups are the connected components. Returns each group's edge indices, ascending; groups in
// the order of the brute-force version (union-find uniting pairs (i, j), i < j, in lexicographic order, then
// groups listed by their union-find root).
std::vector<std::vector<uint32_t>> group_edges(std::span<const EdgeEnds> edges, double merge_m);

}  // namespace detail
}  // namespace host::mapper
