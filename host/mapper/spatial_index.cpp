#include "host/mapper/spatial_index.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "host/mapper/polyline.h"
#include "host/mapper/union_find.h"

namespace host::mapper {

namespace {
// Rounding slack of the cell cover: the column clipping below errs by ~ulp(coordinate) / dx * dy, under 1e-9 m
// for local coordinates within 100 km and cells of at least 5 cm; 10 um leaves a wide margin at no cost.
constexpr double kSlack_m = 1e-5;
constexpr double kMinSide_m = 0.05;
}  // namespace

SegmentGrid::SegmentGrid(double radius_m)
    : radius_m_(radius_m),
      reach_m_(std::max(0.0, radius_m) + kSlack_m),
      side_m_(std::max(reach_m_, kMinSide_m)),
      slots_(64) {}

int64_t SegmentGrid::cell(double v) const { return static_cast<int64_t>(std::floor(v / side_m_)); }

uint64_t SegmentGrid::key(int64_t cx, int64_t cy) {
    // Two cells sharing a key (beyond +-2^31 cells) only add candidates: callers test exactly.
    return (static_cast<uint64_t>(static_cast<uint32_t>(cx)) << 32) | static_cast<uint32_t>(cy);
}

namespace {
// The block of a cell key (8 x 8 cells) and the cell's place in it.
uint64_t block_of(uint64_t key) { return ((key >> 35) << 32) | ((key & 0xffffffffu) >> 3); }
size_t place_in_block(uint64_t key) { return static_cast<size_t>(((key >> 32) & 7) << 3 | (key & 7)); }
}  // namespace

size_t SegmentGrid::home(uint64_t block_key) const {
    uint64_t h = block_key * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
    return static_cast<size_t>(h) & (slots_.size() - 1);
}

uint32_t SegmentGrid::find_block(uint64_t block_key) const {
    for (size_t i = home(block_key);; i = (i + 1) & (slots_.size() - 1)) {
        if (slots_[i].block == kNone) return kNone;
        if (slots_[i].block_key == block_key) return slots_[i].block;
    }
}

void SegmentGrid::grow() {
    std::vector<Slot> old(slots_.size() * 2);
    old.swap(slots_);
    for (const Slot& s : old) {
        if (s.block == kNone) continue;
        size_t i = home(s.block_key);
        while (slots_[i].block != kNone) i = (i + 1) & (slots_.size() - 1);
        slots_[i] = s;
    }
}

SegmentGrid::CellList& SegmentGrid::cell_list(uint64_t key) {
    const uint64_t bk = block_of(key);
    if (last_block_ == kNone || last_block_key_ != bk) {
        uint32_t b = find_block(bk);
        if (b == kNone) {
            if (2 * (used_ + 1) > slots_.size()) grow();
            size_t i = home(bk);
            while (slots_[i].block != kNone) i = (i + 1) & (slots_.size() - 1);
            if (blocks_.size() >= kNone) throw std::length_error("SegmentGrid: more than 2^32 - 1 blocks");
            b = static_cast<uint32_t>(blocks_.size());
            blocks_.emplace_back();
            slots_[i] = {bk, b};
            ++used_;
        }
        last_block_key_ = bk;
        last_block_ = b;
    }
    return blocks_[last_block_][place_in_block(key)];
}

void SegmentGrid::insert(uint32_t line, uint32_t segment, const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                         bool once_per_cell) {
    const double r = reach_m_;
    const double min_x = std::min(p.x(), q.x()), max_x = std::max(p.x(), q.x());
    const double min_y = std::min(p.y(), q.y()), max_y = std::max(p.y(), q.y());
    const double dx = q.x() - p.x(), dy = q.y() - p.y();
    // Column by column, the part of the segment whose r-square reaches into the column, then its y-range.
    // A segment narrower than a cell takes its whole y-range in each column (no division by a tiny dx).
    const bool steep = max_x - min_x <= side_m_;
    for (int64_t cx = cell(min_x - r), cx1 = cell(max_x + r); cx <= cx1; ++cx) {
        double lo = min_y, hi = max_y;
        if (!steep) {
            const double xl = std::max(min_x, static_cast<double>(cx) * side_m_ - r);
            const double xr = std::min(max_x, static_cast<double>(cx + 1) * side_m_ + r);
            const double t0 = std::clamp((xl - p.x()) / dx, 0.0, 1.0), t1 = std::clamp((xr - p.x()) / dx, 0.0, 1.0);
            lo = std::min(p.y() + t0 * dy, p.y() + t1 * dy);
            hi = std::max(p.y() + t0 * dy, p.y() + t1 * dy);
        }
        for (int64_t cy = cell(lo - r), cy1 = cell(hi + r); cy <= cy1; ++cy) {
            CellList& s = cell_list(key(cx, cy));
            // One line is inserted at a time, segment after segment, so its earlier entry in this cell, if any, is
            // the last one: listed once (once_per_cell), or the run it ends goes on.
            if (s.head != kNone) {
                Node& tail = nodes_[s.tail];
                if (tail.line == line && (once_per_cell || tail.last + 1 == segment)) {
                    tail.last = once_per_cell ? tail.last : segment;
                    continue;
                }
            }
            if (nodes_.size() >= kNone) throw std::length_error("SegmentGrid: more than 2^32 - 1 entries");
            const uint32_t at = static_cast<uint32_t>(nodes_.size());
            nodes_.push_back({line, segment, segment, kNone});
            if (s.head == kNone) {
                s.head = at;
            } else {
                nodes_[s.tail].next = at;
            }
            s.tail = at;
        }
    }
}

void SegmentGrid::add(uint32_t line, std::span<const Eigen::Vector2d> points) {
    if (points.empty()) return;
    std::vector<Eigen::Vector2d>& stored = lines_[line];
    stored.assign(points.begin(), points.end());
    add_segments(line, points);
}

void SegmentGrid::add_segments(uint32_t line, std::span<const Eigen::Vector2d> points) {
    if (points.size() == 1) insert(line, 0, points[0], points[0]);
    for (size_t k = 0; k + 1 < points.size(); ++k) insert(line, static_cast<uint32_t>(k), points[k], points[k + 1]);
}

void SegmentGrid::add_line_cells(uint32_t line, std::span<const Eigen::Vector2d> points) {
    if (points.size() == 1) insert(line, 0, points[0], points[0], true);
    for (size_t k = 0; k + 1 < points.size(); ++k) insert(line, 0, points[k], points[k + 1], true);
}

SegmentGrid::Cell SegmentGrid::near(const Eigen::Vector2d& p) const {
    const uint64_t k = key(cell(p.x()), cell(p.y()));
    const uint32_t b = find_block(block_of(k));
    if (b == kNone) return {};
    return {nodes_.data(), blocks_[b][place_in_block(k)].head};
}

bool SegmentGrid::any_within(const Eigen::Vector2d& p) const {
    // distance_to_polyline is sqrt(min(|v0 - p|^2, segment distances^2)); sqrt is monotone, so "some term's
    // sqrt <= radius" is the same decision.
    for (const Entry& e : near(p)) {
        const std::vector<Eigen::Vector2d>& l = lines_.at(e.line);
        if (e.segment == 0 && std::sqrt((l[0] - p).squaredNorm()) <= radius_m_) return true;
        if (l.size() < 2) continue;
        double t;
        if (std::sqrt(segment_distance2(l[e.segment], l[e.segment + 1], p, t)) <= radius_m_) return true;
    }
    return false;
}

namespace detail {

std::vector<std::vector<uint32_t>> group_edges(std::span<const EdgeEnds> edges, double merge_m) {
    const double m2 = merge_m * merge_m;
    // Vertices bucketed by cells a little wider than merge_m: a vertex within merge_m of a is in a's cell or
    // one of its 8 neighbours, whatever the rounding of the cell index.
    const double side = std::fabs(merge_m) * (1.0 + 1e-6) + kSlack_m;
    auto cell = [side](double v) { return static_cast<int64_t>(std::floor(v / side)); };
    auto key = [](int64_t cx, int64_t cy) {
        return (static_cast<uint64_t>(static_cast<uint32_t>(cx)) << 32) | static_cast<uint32_t>(cy);
    };
    std::unordered_map<uint64_t, std::vector<uint32_t>> vertices;
    for (size_t i = 0; i < edges.size(); ++i) {
        const uint32_t id = static_cast<uint32_t>(i);
        vertices[key(cell(edges[i].a.x()), cell(edges[i].a.y()))].push_back(id);
        vertices[key(cell(edges[i].b.x()), cell(edges[i].b.y()))].push_back(id);
    }
    UnionFind uf(edges.size());
    std::vector<uint32_t> cand;
    for (size_t i = 0; i < edges.size(); ++i) {
        const EdgeEnds& e = edges[i];
        // Any partner has a vertex within merge_m of e.a (one of the two pairings puts one there).
        cand.clear();
        const int64_t cx = cell(e.a.x()), cy = cell(e.a.y());
        for (int64_t x = cx - 1; x <= cx + 1; ++x)
            for (int64_t y = cy - 1; y <= cy + 1; ++y)
                if (const auto it = vertices.find(key(x, y)); it != vertices.end())
                    for (const uint32_t j : it->second)
                        if (j > i) cand.push_back(j);
        std::sort(cand.begin(), cand.end());
        cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
        // Ascending j: the union-find sees the brute-force loop's unions in its order, so the roots agree.
        for (const uint32_t j : cand) {
            const EdgeEnds& f = edges[j];
            if (e.image == f.image) continue;
            const bool same = ((e.a - f.a).squaredNorm() <= m2 && (e.b - f.b).squaredNorm() <= m2) ||
                              ((e.a - f.b).squaredNorm() <= m2 && (e.b - f.a).squaredNorm() <= m2);
            if (same) uf.unite(static_cast<uint32_t>(i), j);
        }
    }
    std::map<uint32_t, std::vector<uint32_t>> groups;
    for (size_t i = 0; i < edges.size(); ++i)
        groups[uf.find(static_cast<uint32_t>(i))].push_back(static_cast<uint32_t>(i));
    std::vector<std::vector<uint32_t>> out;
    out.reserve(groups.size());
    for (auto& [root, g] : groups) out.push_back(std::move(g));
    return out;
}

}  // namespace detail
}  // namespace host::mapper
