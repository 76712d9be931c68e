#include "host/mapper/mapper.h"

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <cstdio>
#include <map>

#include "host/mapper/assignment.h"
#include "host/mapper/dbscan.h"
#include "host/mapper/error.h"
#include "host/mapper/spatial_index.h"

namespace host::mapper {
namespace {

// A graph-mapper edge: one per-image cluster, its farthest point pair, and its points (road point indices).
struct Edge {
    Eigen::Vector2d a, b;
    int32_t image = 0;
    std::vector<uint32_t> points;
};

std::vector<Edge> image_edges(const std::vector<LanePoint>& pts, size_t lo, size_t hi, const MapperConfig& cfg) {
    std::vector<double> xy;
    xy.reserve(2 * (hi - lo));
    for (size_t i = lo; i < hi; ++i) xy.insert(xy.end(), {pts[i].p_local.x(), pts[i].p_local.y()});
    const DbscanResult r = dbscan(xy.data(), hi - lo, cfg.graph_eps_m, cfg.graph_min_pts, 1);
    std::vector<Edge> edges(static_cast<size_t>(r.n_clusters));
    for (size_t i = lo; i < hi; ++i)
        if (const int32_t l = r.labels[i - lo]; l >= 0)
            edges[static_cast<size_t>(l)].points.push_back(static_cast<uint32_t>(i));
    for (Edge& e : edges) {
        // Farthest pair: exact for the small clusters of one image (O(m^2) on at most a few hundred points).
        double best = -1.0;
        for (size_t u = 0; u < e.points.size(); ++u)
            for (size_t v = u + 1; v < e.points.size(); ++v) {
                const double d = (pts[e.points[u]].p_local - pts[e.points[v]].p_local).squaredNorm();
                if (d > best) {
                    best = d;
                    e.a = pts[e.points[u]].p_local;
                    e.b = pts[e.points[v]].p_local;
                }
            }
        if (e.points.size() == 1) e.a = e.b = pts[e.points[0]].p_local;
        e.image = pts[lo].image;
    }
    return edges;
}

// Edges of different images are the same lane piece when both vertices pair up within vertex_merge_m.
std::vector<std::vector<uint32_t>> merge_edges(const std::vector<Edge>& edges, double merge_m) {
    std::vector<detail::EdgeEnds> ends(edges.size());
    for (size_t i = 0; i < edges.size(); ++i) ends[i] = {edges[i].a, edges[i].b, edges[i].image};
    std::vector<std::vector<uint32_t>> out;
    for (const std::vector<uint32_t>& group : detail::group_edges(ends, merge_m)) {
        std::vector<uint32_t>& g = out.emplace_back();
        for (const uint32_t i : group) g.insert(g.end(), edges[i].points.begin(), edges[i].points.end());
    }
    return out;
}

// Lanes from a set of road point indices: geometry (cut at kinks), class vote, confidence; appended to `out`.
// Returns whether any was made.
bool make_lanes(const std::vector<LanePoint>& pts, const std::vector<uint32_t>& ids, int64_t road_id,
                const MapperConfig& cfg, std::vector<MappedLane>& out) {
    if (ids.size() < static_cast<size_t>(cfg.min_lane_points)) return false;
    std::vector<Eigen::Vector2d> p(ids.size());
    for (size_t k = 0; k < ids.size(); ++k) p[k] = pts[ids[k]].p_local;
    const std::vector<Eigen::Vector2d> line = fit_polyline(p, cfg.polyline);
    if (line.size() < 2 || polyline_length(line) < cfg.min_lane_length_m) return false;
    std::vector<std::vector<Eigen::Vector2d>> pieces;
    for (const std::vector<Eigen::Vector2d>& k : split_at_kinks(line, cfg.kink_window_m, cfg.kink_turn_rad))
        for (std::vector<Eigen::Vector2d>& q : split_across(k, p, cfg.across)) pieces.push_back(std::move(q));
    if (pieces.empty()) return false;  // all of it ran across its points
    // Each point votes for the piece nearest to it (the whole line when uncut).
    std::vector<std::array<double, kLaneClasses>> votes(pieces.size(), {0.0, 0.0, 0.0});
    std::vector<double> prob_sum(pieces.size(), 0.0), count(pieces.size(), 0.0);
    for (size_t k = 0; k < ids.size(); ++k) {
        size_t best = 0;
        if (pieces.size() > 1) {
            double best_d = std::numeric_limits<double>::infinity();
            for (size_t q = 0; q < pieces.size(); ++q)
                if (const double d = distance_to_polyline(pieces[q], p[k]); d < best_d) best_d = d, best = q;
        }
        votes[best][static_cast<size_t>(pts[ids[k]].lane_class)] += 1.0;
        prob_sum[best] += pts[ids[k]].prob;
        count[best] += 1.0;
    }
    bool made = false;
    for (size_t q = 0; q < pieces.size(); ++q) {
        if (count[q] == 0.0 || polyline_length(pieces[q]) < cfg.min_lane_length_m) continue;
        MappedLane lane;
        lane.points_local = std::move(pieces[q]);
        lane.lane_class = static_cast<int>(std::max_element(votes[q].begin(), votes[q].end()) - votes[q].begin());
        lane.confidence = prob_sum[q] / count[q] * votes[q][static_cast<size_t>(lane.lane_class)] / count[q];
        lane.road_id = road_id;
        lane.road_ids = {road_id};
        lane.n_points = static_cast<size_t>(count[q]);
        out.push_back(std::move(lane));
        made = true;
    }
    return made;
}

}  // namespace

void check_config(const MapperConfig& c) {
    struct Range {
        double value, lo, hi;
        const char* name;
    };
    constexpr double kMaxM = 1e4, kMinEps = 1e-3, kPi = 3.14159265358979323846;
    const Range ranges[] = {
        {c.threshold, 0, 1, "threshold"},
        {c.cluster_eps_m, kMinEps, kMaxM, "cluster_eps_m"},
        {c.graph_eps_m, kMinEps, kMaxM, "graph_eps_m"},
        {c.branch_eps_m, kMinEps, kMaxM, "branch_eps_m"},
        {c.polyline.voxel_m, kMinEps, kMaxM, "polyline.voxel_m"},
        {c.polyline.bin_m, kMinEps, kMaxM, "polyline.bin_m"},
        {c.vertex_merge_m, 0, kMaxM, "vertex_merge_m"},
        {c.cover_m, 0, kMaxM, "cover_m"},
        {c.min_lane_length_m, 0, kMaxM, "min_lane_length_m"},
        {c.join_m, 0, kMaxM, "join_m"},
        {c.kink_window_m, 0, kMaxM, "kink_window_m"},
        {c.across.radius_m, 0, kMaxM, "across_radius_m"},
        {c.across.min_across_m, 0, kMaxM, "across_min_m"},
        {c.across.step_m, 0.01, 100, "across_step_m"},
        {c.across.max_angle_rad, 0, kPi, "across_angle_rad"},
        {c.across.min_share, 0, 1, "across_share"},
        {c.fuse_m, 0, kMaxM, "fuse_m"},
        {c.fuse_min_piece_m, 0, kMaxM, "fuse_min_piece_m"},
        {c.fuse_short_m, 0, kMaxM, "fuse_short_m"},
        {c.fuse_short_radius_m, 0, kMaxM, "fuse_short_radius_m"},
        {c.fuse_depart_m, 0, kMaxM, "fuse_depart_m"},
        {c.fuse_root_m, 0, kMaxM, "fuse_root_m"},
        {c.fuse_root_lateral_m, 0, kMaxM, "fuse_root_lateral_m"},
        {c.fuse_root_slant_m, 0, kMaxM, "fuse_root_slant_m"},
        {c.min_line_length_m, 0, kMaxM, "min_line_length_m"},
        {c.bridge_m, 0, kMaxM, "bridge_m"},
        {c.bridge_lateral_m, 0, kMaxM, "bridge_lateral_m"},
        {c.polyline.link_m, 0, kMaxM, "polyline.link_m"},
        {c.polyline.corridor_m, 0, kMaxM, "polyline.corridor_m"},
        {c.polyline.simplify_tol_m, 0, kMaxM, "polyline.simplify_tol_m"},
        {c.fuse_step_m, 0.01, 100, "fuse_step_m"},
        {c.polyline.end_bin_min_share, 0, 1, "polyline.end_bin_min_share"},
        {c.join_angle_rad, 0, kPi, "join_angle_rad"},
        {c.kink_turn_rad, 0, kPi, "kink_turn_rad"},
        {c.fuse_angle_rad, 0, kPi, "fuse_angle_rad"},
        {c.bridge_angle_rad, 0, kPi, "bridge_angle_rad"},
        {double(c.cluster_min_pts), 1, 1e6, "cluster_min_pts"},
        {double(c.graph_min_pts), 1, 1e6, "graph_min_pts"},
        {double(c.max_branch_rounds), 0, 100, "max_branch_rounds"},
        {double(c.min_lane_points), 0, 1e9, "min_lane_points"},
        {double(c.fuse_cut_crossings), 0, 1, "fuse_cut_crossings"},
        {double(c.bridge_road_mouths), 0, 1, "bridge_road_mouths"},
        {double(c.threads), 1, 256, "threads"},
    };
    for (const Range& r : ranges) {
        if (r.value >= r.lo && r.value <= r.hi) continue;  // NaN fails
        char msg[160];
        std::snprintf(msg, sizeof msg, "MapperConfig: %s = %g is outside [%g, %g]", r.name, r.value, r.lo, r.hi);
        throw Error(msg);
    }
}

std::vector<MappedLane> map_road(const std::vector<LanePoint>& pts, int64_t road_id, const MapperConfig& cfg) {
    check_config(cfg);
    std::vector<MappedLane> lanes;
    if (pts.empty()) return lanes;
    // Clustering mapper: all points of the road at once.
    std::vector<double> xy(2 * pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
        xy[2 * i] = pts[i].p_local.x();
        xy[2 * i + 1] = pts[i].p_local.y();
    }
    const DbscanResult clusters = dbscan(xy.data(), pts.size(), cfg.cluster_eps_m, cfg.cluster_min_pts, cfg.threads);
    // Graph mapper: per image (points of one image are contiguous).
    std::vector<Edge> edges;
    for (size_t lo = 0; lo < pts.size();) {
        size_t hi = lo;
        while (hi < pts.size() && pts[hi].image == pts[lo].image) ++hi;
        std::vector<Edge> e = image_edges(pts, lo, hi, cfg);
        edges.insert(edges.end(), std::make_move_iterator(e.begin()), std::make_move_iterator(e.end()));
        lo = hi;
    }
    const std::vector<std::vector<uint32_t>> groups = merge_edges(edges, cfg.vertex_merge_m);
    // Map merger: w(cluster i, group j) = shared points.
    std::vector<WeightedPair> w;
    for (size_t j = 0; j < groups.size(); ++j)
        for (const uint32_t p : groups[j])
            if (clusters.labels[p] >= 0) w.push_back({clusters.labels[p], static_cast<int32_t>(j), 1.0});
    const AssignmentResult match = max_weight_assignment(clusters.n_clusters, static_cast<int32_t>(groups.size()), w);
    // Matched pairs first, heaviest first: their shared points.
    std::vector<WeightedPair> pairs = match.pairs;
    std::sort(pairs.begin(), pairs.end(),
              [](const WeightedPair& a, const WeightedPair& b) { return a.weight > b.weight; });
    std::vector<uint8_t> group_used(groups.size(), 0);
    for (const WeightedPair& m : pairs) {
        group_used[static_cast<size_t>(m.col)] = 1;
        std::vector<uint32_t> ids;
        for (const uint32_t p : groups[static_cast<size_t>(m.col)])
            if (clusters.labels[p] == m.row) ids.push_back(p);
        make_lanes(pts, ids, road_id, cfg, lanes);
    }
    // What no lane covers yet: the branches of merges and diverges, which the clustering fused into another
    // lane and the assignment could give only one partner. Re-clustered and fitted until nothing new appears.
    SegmentGrid cover(cfg.cover_m);
    size_t indexed = 0;
    for (int round = 0; round < cfg.max_branch_rounds; ++round) {
        for (; indexed < lanes.size(); ++indexed)
            cover.add(static_cast<uint32_t>(indexed), lanes[indexed].points_local);
        std::vector<uint32_t> left;
        for (uint32_t p = 0; p < pts.size(); ++p)
            if (clusters.labels[p] >= 0 && !cover.any_within(pts[p].p_local)) left.push_back(p);
        if (left.size() < static_cast<size_t>(cfg.min_lane_points)) break;
        std::vector<double> lxy(2 * left.size());
        for (size_t k = 0; k < left.size(); ++k) {
            lxy[2 * k] = pts[left[k]].p_local.x();
            lxy[2 * k + 1] = pts[left[k]].p_local.y();
        }
        const DbscanResult rest = dbscan(lxy.data(), left.size(), cfg.branch_eps_m, cfg.cluster_min_pts, cfg.threads);
        std::vector<std::vector<uint32_t>> parts(static_cast<size_t>(rest.n_clusters));
        for (size_t k = 0; k < left.size(); ++k)
            if (rest.labels[k] >= 0) parts[static_cast<size_t>(rest.labels[k])].push_back(left[k]);
        const size_t before = lanes.size();
        for (const std::vector<uint32_t>& ids : parts) make_lanes(pts, ids, road_id, cfg, lanes);
        if (lanes.size() == before) break;
    }
    return lanes;
}

std::vector<MappedLane> map_roads(std::span<const LaneImage> images, const MapperConfig& cfg, size_t* points_out) {
    if (points_out) *points_out = 0;
    std::map<int64_t, std::vector<int32_t>> by_road;
    for (size_t i = 0; i < images.size(); ++i) by_road[images[i].road_id].push_back(static_cast<int32_t>(i));
    std::vector<MappedLane> lanes;
    for (const auto& [road, ids] : by_road) {
        std::vector<LanePoint> pts;
        for (const int32_t i : ids) append_lane_points(images[static_cast<size_t>(i)], i, cfg.threshold, pts);
        if (points_out) *points_out += pts.size();
        std::vector<MappedLane> l = map_road(pts, road, cfg);
        lanes.insert(lanes.end(), std::make_move_iterator(l.begin()), std::make_move_iterator(l.end()));
    }
    return lanes;
}

std::vector<MappedLane> build_map(std::span<const LaneImage> images, const MapperConfig& cfg) {
    return finish_lanes(map_roads(images, cfg), cfg);
}

}  // namespace host::mapper
