#pragma once
// Spatial indexes that turn the mapper's all-pairs searches (edge merging, coverage, lane joining) into
// near-neighbour look-ups. They only narrow the candidates: the exact tests of the brute-force loops decide,
// in the same order, so the mapper's output is unchanged (tests/host/mapper/spatial_index_test.cpp).
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <span>
#include <unordered_map>
#include <vector>

namespace host::mapper {

// Polylines in local metres, their segments bucketed by square cells: a segment is listed in every cell that
// meets its Minkowski sum with a square of half-side radius_m (plus 10 um of slack for rounding), so a point
// within radius_m of a segment finds it in the one cell the point lies in: one look-up per query.
//
// Storage: cells in blocks of 8 x 8, the occupied blocks in an open-addressed table, and one pool of entries,
// each cell's entries a list through the pool in the order they were added (runs of consecutive segments). A line's consecutive cells lie in
// one block (512 bytes), and the table of blocks stays small enough for the caches. It replaced a hash map of
// vectors (a node and a vector a cell: at a 300 km region's merge the join's grid alone took ~15 % of the
// merge's time, mostly cache misses and malloc) and then a table of cells (hashed cells scatter a line over a
// 64 MB table): both grew faster than the region (docs/design/mapper.md "Spatial indexes").
class SegmentGrid {
public:
    struct Entry {
        uint32_t line = 0;     // the caller's id of the polyline
        uint32_t segment = 0;  // joins vertices segment and segment + 1 (a one-vertex line: the vertex)
    };

private:
    static constexpr uint32_t kNone = 0xffffffffu;
    // A run of consecutive segments of one line in one cell (a line's 0.5 m segments reach a 1.5 m cell ~9 at a
    // time: one node for them instead of nine).
    struct Node {
        uint32_t line = 0, first = 0, last = 0;
        uint32_t next = kNone;
    };

public:
    // The entries of one cell, in the order they were added (an input range over the pool's runs).
    class Cell {
    public:
        class iterator {
        public:
            using iterator_category = std::input_iterator_tag;
            using value_type = Entry;
            using difference_type = std::ptrdiff_t;
            using pointer = void;
            using reference = Entry;
            iterator() = default;
            iterator(const Node* nodes, uint32_t at)
                : nodes_(nodes), at_(at), segment_(at == kNone ? 0 : nodes[at].first) {}
            Entry operator*() const { return {nodes_[at_].line, segment_}; }
            iterator& operator++() {
                if (segment_ < nodes_[at_].last) {
                    ++segment_;
                } else {
                    at_ = nodes_[at_].next;
                    segment_ = at_ == kNone ? 0 : nodes_[at_].first;
                }
                return *this;
            }
            iterator operator++(int) {
                iterator old = *this;
                ++*this;
                return old;
            }
            bool operator==(const iterator& o) const { return at_ == o.at_ && segment_ == o.segment_; }
            bool operator!=(const iterator& o) const { return !(*this == o); }

        private:
            const Node* nodes_ = nullptr;
            uint32_t at_ = kNone, segment_ = 0;
        };
        Cell() = default;
        Cell(const Node* nodes, uint32_t head) : nodes_(nodes), head_(head) {}
        iterator begin() const { return {nodes_, head_}; }
        iterator end() const { return {nodes_, kNone}; }
        bool empty() const { return head_ == kNone; }

    private:
        const Node* nodes_ = nullptr;
        uint32_t head_ = kNone;
    };

    explicit SegmentGrid(double radius_m);
    // Adds a polyline under the caller's id, each id once (ids need not be dense or ordered; an empty line is
    // ignored). Its points are kept for any_within().
    void add(uint32_t line, std::span<const Eigen::Vector2d> points);
    // Buckets the polyline's segments as add() does, without keeping its points (any_within() does not see it):
    // for callers that keep the lines themselves.
    void add_segments(uint32_t line, std::span<const Eigen::Vector2d> points);
    // Buckets the polyline without keeping its points: near() lists the line once in each cell that one of its
    // segments reaches (Entry::segment 0), any_within() does not see it. For callers that want the lines near a
    // point, not their segments (a lane's consecutive segments list it ~5 times per cell otherwise). An id may be
    // given several times (more pieces of one line; a cell may then list it once per piece).
    void add_line_cells(uint32_t line, std::span<const Eigen::Vector2d> points);
    // The entries that may lie within radius_m of p (a superset), valid until the next add.
    Cell near(const Eigen::Vector2d& p) const;
    // Exactly: distance_to_polyline(line, p) <= radius_m for some added line, with the same arithmetic.
    bool any_within(const Eigen::Vector2d& p) const;
    double radius_m() const { return radius_m_; }

private:
    struct CellList {
        uint32_t head = kNone, tail = kNone;  // head == kNone: an empty cell
    };
    using Block = std::array<CellList, 64>;
    struct Slot {
        uint64_t block_key = 0;
        uint32_t block = kNone;  // index into blocks_; kNone: a free slot
    };
    int64_t cell(double v) const;
    static uint64_t key(int64_t cx, int64_t cy);
    size_t home(uint64_t block_key) const;
    uint32_t find_block(uint64_t block_key) const;  // kNone when absent
    CellList& cell_list(uint64_t key);              // the cell's list, its block made if new
    void grow();
    void insert(uint32_t line, uint32_t segment, const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                bool once_per_cell = false);
    double radius_m_, reach_m_, side_m_;
    std::vector<Slot> slots_;  // a power of two, at most half full
    size_t used_ = 0;
    std::vector<Block> blocks_;
    uint64_t last_block_key_ = 0;  // the block of the last cell_list(): consecutive cells mostly share it
    uint32_t last_block_ = kNone;
    std::vector<Node> nodes_;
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
