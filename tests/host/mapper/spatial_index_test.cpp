// The spatial indexes of the mapper against the brute-force loops they replaced (kept here as the reference):
// the same coverage decisions, the same edge groups in the same order, the same joined lanes bit for bit.
#include "host/mapper/spatial_index.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>

#include "host/mapper/mapper.h"
#include "host/mapper/polyline.h"
#include "host/mapper/union_find.h"

using host::mapper::concatenate_lanes;
using host::mapper::MappedLane;
using host::mapper::MapperConfig;
using host::mapper::SegmentGrid;
using Polyline = std::vector<Eigen::Vector2d>;

namespace {

// Random walks: segments from 1 cm to 40 m (long ones as Douglas-Peucker leaves on straights), some exactly
// axis-parallel, some lines a single vertex.
std::vector<Polyline> random_lines(size_t n, std::mt19937_64& rng, double extent_m) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Polyline> lines(n);
    for (Polyline& l : lines) {
        Eigen::Vector2d p(u(rng) * extent_m - extent_m / 2, u(rng) * extent_m - extent_m / 2);
        l.push_back(p);
        const int kind = static_cast<int>(u(rng) * 10);
        const size_t n_vertices = kind == 0 ? 1 : 2 + static_cast<size_t>(u(rng) * 8);
        double h = u(rng) * 6.283185307179586;
        for (size_t k = 1; k < n_vertices; ++k) {
            const double len = u(rng) < 0.2 ? 5.0 + u(rng) * 35.0 : 0.01 + u(rng) * 3.0;
            h += (u(rng) - 0.5) * 0.8;
            Eigen::Vector2d step(std::cos(h), std::sin(h));
            if (kind == 1) step = Eigen::Vector2d(0.0, 1.0);  // vertical: the column clipping's corner case
            if (kind == 2) step = Eigen::Vector2d(-1.0, 0.0);
            p += len * step;
            l.push_back(p);
        }
    }
    return lines;
}

// Query points: uniform, and exactly radius_m off a line's vertices (ties at the radius).
std::vector<Eigen::Vector2d> query_points(const std::vector<Polyline>& lines, double radius_m, double extent_m,
                                          std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Eigen::Vector2d> q;
    for (int k = 0; k < 4000; ++k) q.emplace_back(u(rng) * extent_m - extent_m / 2, u(rng) * extent_m - extent_m / 2);
    for (const Polyline& l : lines)
        for (const Eigen::Vector2d& v : l) {
            q.push_back(v + Eigen::Vector2d(radius_m, 0.0));
            q.push_back(v - Eigen::Vector2d(0.0, radius_m));
            const double a = u(rng) * 6.283185307179586, f = 0.9 + 0.2 * u(rng);
            q.push_back(v + f * radius_m * Eigen::Vector2d(std::cos(a), std::sin(a)));
        }
    return q;
}

// Calls f(i, k) for every segment k of lines[i] (a one-vertex line: its vertex, k = 0) within radius_m of p.
template <class F>
void for_each_segment_within(const std::vector<Polyline>& lines, const Eigen::Vector2d& p, double radius_m, F f) {
    for (size_t i = 0; i < lines.size(); ++i)
        for (size_t k = 0; k + 1 < std::max<size_t>(2, lines[i].size()); ++k) {
            const Eigen::Vector2d& a = lines[i][k];
            const Eigen::Vector2d& b = lines[i].size() > 1 ? lines[i][k + 1] : a;
            double t;
            if (std::sqrt(host::mapper::segment_distance2(a, b, p, t)) <= radius_m) f(i, k);
        }
}

}  // namespace

TEST(SegmentGrid, AnyWithinIsTheBruteForceDecision) {
    for (const double radius : {0.5, 1.5, 0.0}) {
        std::mt19937_64 rng(7 + static_cast<uint64_t>(radius * 10));
        const double extent = 120.0;
        const std::vector<Polyline> lines = random_lines(60, rng, extent);
        SegmentGrid grid(radius);
        for (size_t i = 0; i < lines.size(); ++i) grid.add(static_cast<uint32_t>(i), lines[i]);
        size_t inside = 0;
        for (const Eigen::Vector2d& p : query_points(lines, radius, extent, rng)) {
            bool brute = false;
            for (const Polyline& l : lines) brute |= host::mapper::distance_to_polyline(l, p) <= radius;
            ASSERT_EQ(grid.any_within(p), brute) << "radius " << radius << " at (" << p.x() << ", " << p.y() << ")";
            inside += brute;
        }
        EXPECT_GT(inside, 100u) << "the queries should hit lines often";
    }
}

TEST(SegmentGrid, NearListsEverySegmentWithinTheRadius) {
    std::mt19937_64 rng(11);
    const double radius = 1.5, extent = 80.0;
    const std::vector<Polyline> lines = random_lines(40, rng, extent);
    SegmentGrid grid(radius);
    for (size_t i = 0; i < lines.size(); ++i) grid.add(static_cast<uint32_t>(100 + 3 * i), lines[i]);  // sparse ids
    for (const Eigen::Vector2d& p : query_points(lines, radius, extent, rng))
        for_each_segment_within(lines, p, radius, [&](size_t i, size_t k) {
            const auto near = grid.near(p);
            const bool listed = std::any_of(near.begin(), near.end(), [&](const SegmentGrid::Entry& e) {
                return e.line == 100 + 3 * i && e.segment == k;
            });
            ASSERT_TRUE(listed) << "line " << i << " segment " << k << " at (" << p.x() << ", " << p.y() << ")";
        });
}

// Over a region of kilometres the table of blocks grows many times, and lines cross blocks and negative
// coordinates: every segment within the radius is still listed, and each cell lists its entries in the order
// they were added (ties in the mapper's searches go to the first, so the order is part of the result).
TEST(SegmentGrid, ALargeRegionListsEverySegmentInTheOrderAdded) {
    std::mt19937_64 rng(29);
    const double radius = 1.5, extent = 6000.0;
    std::vector<Polyline> lines = random_lines(3000, rng, extent);
    SegmentGrid grid(radius), cells(radius);
    for (size_t i = 0; i < lines.size(); ++i) {
        grid.add(static_cast<uint32_t>(i), lines[i]);
        cells.add_line_cells(static_cast<uint32_t>(i), lines[i]);
    }
    std::uniform_real_distribution<double> u(0.0, 1.0);
    size_t found = 0;
    for (int q = 0; q < 6000; ++q) {
        const Polyline& l = lines[static_cast<size_t>(u(rng) * lines.size())];
        const Eigen::Vector2d p =
            l[static_cast<size_t>(u(rng) * l.size())] + Eigen::Vector2d(u(rng) - 0.5, u(rng) - 0.5) * 2.0 * radius;
        std::vector<std::pair<uint32_t, uint32_t>> listed;
        for (const SegmentGrid::Entry& e : grid.near(p)) listed.emplace_back(e.line, e.segment);
        ASSERT_TRUE(std::is_sorted(listed.begin(), listed.end()));
        ASSERT_EQ(std::adjacent_find(listed.begin(), listed.end()), listed.end());
        std::vector<uint32_t> by_line;
        for (const SegmentGrid::Entry& e : cells.near(p)) by_line.push_back(e.line);
        ASSERT_TRUE(std::is_sorted(by_line.begin(), by_line.end()));
        ASSERT_EQ(std::adjacent_find(by_line.begin(), by_line.end()), by_line.end());  // once per cell
        for_each_segment_within(lines, p, radius, [&](size_t i, size_t k) {
            ++found;
            ASSERT_TRUE(std::binary_search(listed.begin(), listed.end(),
                                           std::pair<uint32_t, uint32_t>(uint32_t(i), uint32_t(k))));
            ASSERT_TRUE(std::binary_search(by_line.begin(), by_line.end(), uint32_t(i)));
        });
    }
    EXPECT_GT(found, 6000u);  // the queries lie near lines: most find several segments
}

namespace {

// The brute-force edge merging the mapper used before the grid.
std::vector<std::vector<uint32_t>> brute_group_edges(const std::vector<host::mapper::detail::EdgeEnds>& edges,
                                                     double merge_m) {
    host::mapper::UnionFind uf(edges.size());
    const double m2 = merge_m * merge_m;
    for (size_t i = 0; i < edges.size(); ++i)
        for (size_t j = i + 1; j < edges.size(); ++j) {
            const auto& e = edges[i];
            const auto& f = edges[j];
            if (e.image == f.image) continue;
            const bool same = ((e.a - f.a).squaredNorm() <= m2 && (e.b - f.b).squaredNorm() <= m2) ||
                              ((e.a - f.b).squaredNorm() <= m2 && (e.b - f.a).squaredNorm() <= m2);
            if (same) uf.unite(static_cast<uint32_t>(i), static_cast<uint32_t>(j));
        }
    std::map<uint32_t, std::vector<uint32_t>> groups;
    for (size_t i = 0; i < edges.size(); ++i)
        groups[uf.find(static_cast<uint32_t>(i))].push_back(static_cast<uint32_t>(i));
    std::vector<std::vector<uint32_t>> out;
    for (auto& [root, g] : groups) out.push_back(std::move(g));
    return out;
}

}  // namespace

TEST(GroupEdges, SameGroupsInTheSameOrderAsAllPairs) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (const double merge_m : {1.0, 0.3}) {
        // Edges of consecutive tiles along a few lanes, shifted by up to ~1.2 m, both orientations, plus
        // vertices exactly merge_m apart.
        std::vector<host::mapper::detail::EdgeEnds> edges;
        for (int lane = 0; lane < 6; ++lane)
            for (int tile = 0; tile < 300; ++tile) {
                const double s = tile * 0.5 + (u(rng) - 0.5) * 1.2;
                Eigen::Vector2d a(s, lane * 3.5 + (u(rng) - 0.5) * 0.4), b(s + 60.0, lane * 3.5 + (u(rng) - 0.5) * 0.4);
                if (u(rng) < 0.5) std::swap(a, b);
                edges.push_back({a, b, tile});
                if (u(rng) < 0.1)
                    edges.push_back({a + Eigen::Vector2d(merge_m, 0.0), b - Eigen::Vector2d(0.0, merge_m), tile + 1});
            }
        std::shuffle(edges.begin(), edges.end(), rng);
        const auto grid = host::mapper::detail::group_edges(edges, merge_m);
        const auto brute = brute_group_edges(edges, merge_m);
        EXPECT_EQ(grid, brute) << "merge_m " << merge_m;
        EXPECT_LT(brute.size(), edges.size() * 4 / 5) << "the set should merge a lot";
        EXPECT_GT(brute.size(), 6u);
    }
}

namespace {

// The all-pairs lane joining the mapper used before the grid (its rule, verbatim).
Eigen::Vector2d end_direction(const Polyline& l) {
    const Eigen::Vector2d& e = l.back();
    for (size_t i = l.size() - 1; i-- > 0;)
        if ((e - l[i]).norm() >= 2.0 || i == 0) return (e - l[i]).normalized();
    return Eigen::Vector2d::UnitX();
}

Eigen::Vector2d direction_at(const Polyline& l, double s) {
    double arc = 0.0;
    for (size_t i = 1; i < l.size(); ++i) {
        const double seg = (l[i] - l[i - 1]).norm();
        if (arc + seg >= s || i + 1 == l.size()) return (l[i] - l[i - 1]).normalized();
        arc += seg;
    }
    return Eigen::Vector2d::UnitX();
}

struct BruteJoin {
    size_t a = 0, b = 0;
    bool reverse_a = false, reverse_b = false;
    double arc_b = 0.0;
    double gap_m = std::numeric_limits<double>::infinity();
};

std::optional<BruteJoin> brute_try_join(const Polyline& a, const Polyline& b, const MapperConfig& cfg) {
    double arc = 0.0;
    const double gap = host::mapper::distance_to_polyline(b, a.back(), &arc);
    if (gap > cfg.join_m || arc > host::mapper::polyline_length(b) - 0.5) return std::nullopt;
    if (host::mapper::distance_to_polyline(a, b.front()) > cfg.join_m) return std::nullopt;
    if (end_direction(a).dot(direction_at(b, arc)) < std::cos(cfg.join_angle_rad)) return std::nullopt;
    BruteJoin j;
    j.arc_b = arc;
    j.gap_m = gap;
    return j;
}

Polyline reversed(Polyline l) {
    std::reverse(l.begin(), l.end());
    return l;
}

std::vector<MappedLane> brute_join_lanes(std::vector<MappedLane> lanes, const MapperConfig& cfg) {
    for (;;) {
        std::optional<BruteJoin> best;
        for (size_t i = 0; i < lanes.size(); ++i)
            for (size_t k = 0; k < lanes.size(); ++k) {
                if (i == k) continue;
                for (const bool ra : {false, true})
                    for (const bool rb : {false, true}) {
                        const Polyline la = ra ? reversed(lanes[i].points_local) : lanes[i].points_local;
                        const Polyline lb = rb ? reversed(lanes[k].points_local) : lanes[k].points_local;
                        std::optional<BruteJoin> j = brute_try_join(la, lb, cfg);
                        if (j && (!best || j->gap_m < best->gap_m)) {
                            *j = {i, k, ra, rb, j->arc_b, j->gap_m};
                            best = j;
                        }
                    }
            }
        if (!best) break;
        const MappedLane& a = lanes[best->a];
        const MappedLane& b = lanes[best->b];
        const Polyline la = best->reverse_a ? reversed(a.points_local) : a.points_local;
        const Polyline lb = best->reverse_b ? reversed(b.points_local) : b.points_local;
        MappedLane joined = concatenate_lanes(a, b, la, lb, best->arc_b);  // the pair search is under test, not this
        const size_t hi = std::max(best->a, best->b), lo = std::min(best->a, best->b);
        lanes.erase(lanes.begin() + static_cast<std::ptrdiff_t>(hi));
        lanes.erase(lanes.begin() + static_cast<std::ptrdiff_t>(lo));
        lanes.push_back(std::move(joined));
    }
    return lanes;
}

// Overlapping pieces of a few curved lane lines (as consecutive roads give), each stored either way, with
// jitter, plus pieces of lines that cross them; some pieces exactly repeated (ties in the gap).
std::vector<MappedLane> random_pieces(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<MappedLane> pieces;
    int64_t road = 1;
    for (int line = 0; line < 8; ++line) {
        const double y0 = line * 3.5, bend = (u(rng) - 0.5) * 0.004, heading = line < 6 ? 0.0 : 1.4;
        const double c = std::cos(heading), sn = std::sin(heading);
        auto at = [=](double s) {
            const double off = bend * s * s;  // along (c, sn), across (-sn, c)
            return Eigen::Vector2d(s * c - off * sn, y0 + s * sn + off * c);
        };
        for (double s0 = 0.0; s0 < 300.0; s0 += 20.0 + u(rng) * 40.0) {
            const double s1 = s0 + 15.0 + u(rng) * 50.0, overlap = u(rng) * 6.0 - 1.0;
            MappedLane l;
            for (double s = std::max(0.0, s0 - overlap); s <= s1; s += 0.5 + u(rng))
                l.points_local.push_back(at(s) + Eigen::Vector2d((u(rng) - 0.5) * 0.1, (u(rng) - 0.5) * 0.1));
            if (l.points_local.size() < 2) continue;
            if (u(rng) < 0.5) std::reverse(l.points_local.begin(), l.points_local.end());
            l.lane_class = static_cast<int>(u(rng) * 3);
            l.confidence = u(rng);
            l.n_points = 20 + static_cast<size_t>(u(rng) * 500);
            l.road_id = road;
            l.road_ids = {road++};
            pieces.push_back(l);
            if (u(rng) < 0.05) pieces.push_back(l);
        }
    }
    std::shuffle(pieces.begin(), pieces.end(), rng);
    return pieces;
}

void expect_same_lanes(const std::vector<MappedLane>& got, const std::vector<MappedLane>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
        ASSERT_EQ(got[i].points_local.size(), want[i].points_local.size()) << "lane " << i;
        for (size_t k = 0; k < got[i].points_local.size(); ++k)
            ASSERT_EQ(got[i].points_local[k], want[i].points_local[k]) << "lane " << i << " vertex " << k;
        EXPECT_EQ(got[i].lane_class, want[i].lane_class);
        EXPECT_EQ(got[i].confidence, want[i].confidence);
        EXPECT_EQ(got[i].road_id, want[i].road_id);
        EXPECT_EQ(got[i].road_ids, want[i].road_ids);
        EXPECT_EQ(got[i].n_points, want[i].n_points);
    }
}

}  // namespace

TEST(JoinLanes, SameResultAsAllPairs) {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        std::mt19937_64 rng(seed);
        const std::vector<MappedLane> pieces = random_pieces(rng);
        MapperConfig cfg;
        const std::vector<MappedLane> want = brute_join_lanes(pieces, cfg);
        ASSERT_LT(want.size(), pieces.size()) << "seed " << seed << ": the pieces should join";
        SCOPED_TRACE("seed " + std::to_string(seed));
        expect_same_lanes(host::mapper::join_lanes(pieces, cfg), want);
    }
}

TEST(JoinLanes, EmptyAndSingleVertexLanes) {
    std::vector<MappedLane> lanes(3);
    lanes[1].points_local = {{0.0, 0.0}};
    lanes[2].points_local = {{0.5, 0.0}, {10.0, 0.0}};
    const std::vector<MappedLane> got = host::mapper::join_lanes(lanes, MapperConfig{});
    // The single vertex continues into the line (its end within 1.5 m, the line goes on past it).
    ASSERT_EQ(got.size(), 2u);
    EXPECT_TRUE(got[0].points_local.empty());
    EXPECT_EQ(got[1].points_local.front(), Eigen::Vector2d(0.0, 0.0));
}
