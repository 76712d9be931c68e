// Fusing the copies of one painted line. Overlapping tiles each see a line, and the network places it a little
// differently in each (0.2-0.8 m apart on the demo town, median 0.6 m): the per-road mapper keeps those views
// as parallel lanes. Here the best-supported line is the skeleton, every other line's stretch that runs beside
// an accepted line (within fuse_m, parallel within fuse_angle_rad) becomes an observation of it, and what runs
// beside nothing becomes a new line. Each accepted line then moves, sample by sample, to the support-weighted
// mean lateral position of its observations: the views are averaged, not just dropped.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include "host/mapper/mapper.h"
#include "host/mapper/spatial_index.h"

namespace host::mapper {
namespace {

// A line resampled every step: positions, unit tangents, and per sample the observations' weighted offsets.
struct Track {
    std::vector<Eigen::Vector2d> p, t;
    double length_m = 0.0;  // of p, which stays put until finish_track
    std::vector<double> offset_sum, weight_sum;
    std::array<double, kLaneClasses> class_votes{0.0, 0.0, 0.0};
    double confidence_sum = 0.0, confidence_weight = 0.0;
    size_t n_points = 0;
    int64_t road_id = 0;
    std::vector<int64_t> road_ids;
};

std::vector<Eigen::Vector2d> resample(const std::vector<Eigen::Vector2d>& line, double step_m) {
    std::vector<Eigen::Vector2d> out;
    const double length = polyline_length(line);
    const int n = std::max(1, static_cast<int>(std::lround(length / step_m)));
    const double step = length / n;
    size_t seg = 0;
    double seg_start = 0.0;
    for (int k = 0; k <= n; ++k) {
        const double s = std::min(length, k * step);
        while (seg + 2 < line.size() && seg_start + (line[seg + 1] - line[seg]).norm() < s) {
            seg_start += (line[seg + 1] - line[seg]).norm();
            ++seg;
        }
        const double len = (line[seg + 1] - line[seg]).norm();
        const double u = len > 0.0 ? std::clamp((s - seg_start) / len, 0.0, 1.0) : 0.0;
        out.push_back(line[seg] + u * (line[seg + 1] - line[seg]));
    }
    return out;
}

std::vector<Eigen::Vector2d> tangents(const std::vector<Eigen::Vector2d>& p) {
    std::vector<Eigen::Vector2d> t(p.size(), Eigen::Vector2d::UnitX());
    for (size_t i = 0; i < p.size(); ++i) {
        const Eigen::Vector2d d = p[std::min(i + 1, p.size() - 1)] - p[i > 0 ? i - 1 : 0];
        if (d.norm() > 0.0) t[i] = d.normalized();
    }
    return t;
}

double support(const MappedLane& l) { return std::max<double>(1.0, static_cast<double>(l.n_points)); }

Track make_track(std::vector<Eigen::Vector2d> p, const MappedLane& from, double weight) {
    Track tr;
    tr.t = tangents(p);
    tr.length_m = polyline_length(p);
    tr.p = std::move(p);
    // The line itself is one observation at offset 0, with its own support.
    tr.offset_sum.assign(tr.p.size(), 0.0);
    tr.weight_sum.assign(tr.p.size(), weight);
    tr.road_id = from.road_id;
    tr.road_ids = from.road_ids;
    return tr;
}

void add_votes(Track& tr, const MappedLane& l, double length_m, double weight) {
    tr.class_votes[static_cast<size_t>(l.lane_class)] += length_m * weight;
    tr.confidence_sum += l.confidence * length_m * weight;
    tr.confidence_weight += length_m * weight;
    for (const int64_t r : l.road_ids)
        if (std::find(tr.road_ids.begin(), tr.road_ids.end(), r) == tr.road_ids.end()) tr.road_ids.push_back(r);
}

// The accepted sample nearest to p among the tracks beside it: within fuse_m and parallel. -1 when none.
struct Hit {
    int64_t track = -1;
    size_t sample = 0;
    double offset = 0.0;  // signed: along the track's left normal
};

Hit nearest_beside(const std::vector<Track>& tracks, const SegmentGrid& grid, const Eigen::Vector2d& p,
                   const Eigen::Vector2d& t, double radius_m, const MapperConfig& cfg) {
    Hit best;
    double best_d2 = radius_m * radius_m;
    const double min_cos = std::cos(cfg.fuse_angle_rad);
    for (const SegmentGrid::Entry& e : grid.near(p)) {
        const Track& tr = tracks[e.line];
        const size_t i = e.segment, j = std::min<size_t>(i + 1, tr.p.size() - 1);
        double u = 0.0;
        const double d2 = segment_distance2(tr.p[i], tr.p[j], p, u);
        if (d2 > best_d2 || std::abs(tr.t[i].dot(t)) < min_cos) continue;
        best_d2 = d2;
        best.track = e.line;
        best.sample = u < 0.5 ? i : j;
        const Eigen::Vector2d n(-tr.t[best.sample].y(), tr.t[best.sample].x());
        best.offset = (p - tr.p[best.sample]).dot(n);
    }
    return best;
}

// A line that leaves an accepted line sideways (a diverging or merging lane) runs beside it only near the split:
// that stretch is the branch's root, not a view of the accepted line, and averaging it in would pull the
// accepted line towards the branch. The lane leaves sideways when, next to a stretch beside the line, it goes
// on beside nothing for fuse_depart_m and ends up clearly farther than fuse_m from the line while still
// projecting inside it (a copy that outlasts the line projects past its end; a noisy copy that strays for a
// metre comes back). The root, the stretch's last fuse_root_m before the lane leaves and the rest of it farther
// than fuse_root_lateral_m from the line, stays with the lane.
// A lane that comes in from the side, runs beside the line and leaves it again (joined lanes through a junction
// whose true lines share a segment: Lanelet2 Karlsruhe's guidance lines) has two roots: there the stretch is one
// painted line, so the whole stretch is kept out of the line's mean and drawn by nobody (kIgnored): the lane is
// cut into its approach and its departure. Kept, its roots were copies of the shared segment (10-20 m each on
// Karlsruhe's oracle map).
constexpr int64_t kIgnored = -2;
void release_branch_roots(const std::vector<Track>& tracks, const std::vector<Eigen::Vector2d>& p,
                          std::vector<Hit>& hits, double radius_m, const MapperConfig& cfg) {
    const auto steps = [&](double m) { return static_cast<std::ptrdiff_t>(std::ceil(m / cfg.fuse_step_m)); };
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(hits.size());
    const auto leaves = [&](int64_t track, std::ptrdiff_t from, std::ptrdiff_t dir) {
        const std::ptrdiff_t last = from + dir * steps(cfg.fuse_depart_m);
        if (last < 0 || last >= n) return false;
        for (std::ptrdiff_t k = from; k != last + dir; k += dir)
            if (hits[static_cast<size_t>(k)].track == track) return false;
        const Track& tr = tracks[static_cast<size_t>(track)];
        double arc = 0.0;
        const double d = distance_to_polyline(tr.p, p[static_cast<size_t>(last)], &arc);
        return d > radius_m + 0.25 && arc > 1e-6 && arc < tr.length_m - 1e-6;
    };
    std::vector<uint8_t> release(hits.size(), 0);
    for (std::ptrdiff_t a = 0; a < n;) {
        const int64_t track = hits[static_cast<size_t>(a)].track;
        std::ptrdiff_t b = a;
        while (b < n && hits[static_cast<size_t>(b)].track == track) ++b;
        if (track >= 0) {
            const bool in = a > 0 && leaves(track, a - 1, -1), out = b < n && leaves(track, b, +1);
            const uint8_t mark = in && out && cfg.fuse_cut_crossings ? 2 : 1;
            if (mark == 2)  // a crossing: the whole shared stretch, however long the roots
                for (std::ptrdiff_t k = a; k < b; ++k) release[static_cast<size_t>(k)] = mark;
            // The root: its last fuse_root_m, and on inwards while it is still farther than fuse_root_lateral_m
            // from the line (a branch leaving at a slant stays near the line for metres: averaged in, those
            // metres would pull the line towards it), if that ends within fuse_root_slant_m (farther out for
            // longer, it is a copy running beside the line before it turns away, not a slant).
            const std::ptrdiff_t fixed = steps(cfg.fuse_root_m), slant = steps(cfg.fuse_root_slant_m);
            const auto far = [&](std::ptrdiff_t k) {
                return std::abs(hits[static_cast<size_t>(k)].offset) > cfg.fuse_root_lateral_m;
            };
            const auto root_length = [&](std::ptrdiff_t from, std::ptrdiff_t dir, std::ptrdiff_t count) {
                std::ptrdiff_t len = std::min(fixed, count);
                while (len < count && far(from + dir * len)) ++len;
                return len > fixed + slant ? std::min(fixed, count) : len;
            };
            if (in)
                for (std::ptrdiff_t k = a, len = root_length(a, +1, b - a); k < a + len; ++k)
                    release[static_cast<size_t>(k)] = mark;
            if (out)
                for (std::ptrdiff_t k = b - 1, len = root_length(b - 1, -1, b - a); k > b - 1 - len; --k)
                    release[static_cast<size_t>(k)] = mark;
        }
        a = b;
    }
    for (size_t k = 0; k < hits.size(); ++k)
        if (release[k]) hits[k].track = release[k] == 2 ? kIgnored : -1;
}

MappedLane finish_track(Track& tr, const MapperConfig& cfg) {
    // Support-weighted mean offsets, smoothed [1 2 1]/4 along the line (ends kept), applied along the normal.
    const size_t n = tr.p.size();
    std::vector<double> off(n);
    for (size_t i = 0; i < n; ++i) off[i] = tr.offset_sum[i] / tr.weight_sum[i];
    std::vector<double> smooth = off;
    for (size_t i = 1; i + 1 < n; ++i) smooth[i] = 0.25 * off[i - 1] + 0.5 * off[i] + 0.25 * off[i + 1];
    std::vector<Eigen::Vector2d> moved(n);
    for (size_t i = 0; i < n; ++i) moved[i] = tr.p[i] + smooth[i] * Eigen::Vector2d(-tr.t[i].y(), tr.t[i].x());
    MappedLane l;
    l.points_local = simplify(moved, cfg.polyline.simplify_tol_m);
    l.lane_class =
        static_cast<int>(std::max_element(tr.class_votes.begin(), tr.class_votes.end()) - tr.class_votes.begin());
    l.confidence = tr.confidence_weight > 0.0 ? tr.confidence_sum / tr.confidence_weight : 0.0;
    l.road_id = tr.road_id;
    l.road_ids = tr.road_ids;
    l.n_points = tr.n_points;
    return l;
}

}  // namespace

std::vector<MappedLane> fuse_lanes(std::vector<MappedLane> lanes, const MapperConfig& cfg) {
    if (cfg.fuse_m <= 0.0 || lanes.size() < 2) return lanes;
    // Best-supported first (ties in list order), so the skeleton of a line is its most observed view.
    std::vector<size_t> order(lanes.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return support(lanes[a]) > support(lanes[b]); });
    std::vector<Track> tracks;
    SegmentGrid grid(std::max(cfg.fuse_m, cfg.fuse_short_radius_m));
    const double step = cfg.fuse_step_m;
    for (const size_t li : order) {
        const MappedLane& lane = lanes[li];
        if (lane.points_local.size() < 2) continue;
        const double w = support(lane);
        // A short piece beside a line is a stray view of it even a little farther out: a real line that close to
        // another runs along it, not for a few metres.
        const double radius = polyline_length(lane.points_local) < cfg.fuse_short_m
                                  ? std::max(cfg.fuse_m, cfg.fuse_short_radius_m)
                                  : cfg.fuse_m;
        const std::vector<Eigen::Vector2d> p = resample(lane.points_local, step);
        const std::vector<Eigen::Vector2d> t = tangents(p);
        std::vector<Hit> hits(p.size());
        for (size_t k = 0; k < p.size(); ++k) hits[k] = nearest_beside(tracks, grid, p[k], t[k], radius, cfg);
        release_branch_roots(tracks, p, hits, radius, cfg);
        // Stretches beside an accepted line are observations of it; the rest become new lines. A new line keeps
        // one covered sample at each side so that join_lanes sees it continue the line it leaves.
        std::vector<std::pair<size_t, size_t>> beside;  // (track, samples beside it): the lane's points are shared
        for (size_t k = 0; k < p.size(); ++k) {
            if (hits[k].track < 0) continue;  // beside nothing, or an ignored root
            const size_t id = static_cast<size_t>(hits[k].track);
            Track& tr = tracks[id];
            tr.offset_sum[hits[k].sample] += w * hits[k].offset;
            tr.weight_sum[hits[k].sample] += w;
            add_votes(tr, lane, step, w);
            if (beside.empty() || beside.back().first != id) beside.emplace_back(id, 0);
            ++beside.back().second;
        }
        for (const auto& [id, samples] : beside) tracks[id].n_points += lane.n_points * samples / p.size();
        for (size_t k = 0; k < p.size();) {
            if (hits[k].track != -1) {
                ++k;
                continue;
            }
            size_t end = k;
            while (end < p.size() && hits[end].track == -1) ++end;
            const size_t lo = k > 0 ? k - 1 : k, hi = end < p.size() ? end + 1 : end;
            if ((hi - lo) >= 2 && (end - k) * step >= cfg.fuse_min_piece_m) {
                std::vector<Eigen::Vector2d> piece(p.begin() + static_cast<std::ptrdiff_t>(lo),
                                                   p.begin() + static_cast<std::ptrdiff_t>(hi));
                Track tr = make_track(std::move(piece), lane, w);
                add_votes(tr, lane, (hi - lo - 1) * step, w);
                tr.n_points = lane.n_points * (end - k) / p.size();
                const uint32_t id = static_cast<uint32_t>(tracks.size());
                grid.add_segments(id, tr.p);
                tracks.push_back(std::move(tr));
            }
            k = end;
        }
    }
    std::vector<MappedLane> out;
    out.reserve(tracks.size());
    for (Track& tr : tracks) out.push_back(finish_track(tr, cfg));
    return out;
}

std::vector<MappedLane> finish_lanes(std::vector<MappedLane> road_lanes, const MapperConfig& cfg,
                                     const BridgeFilter& allow_bridge) {
    check_config(cfg);
    std::vector<MappedLane> lanes = join_lanes(std::move(road_lanes), cfg);
    if (cfg.fuse_m <= 0.0) return lanes;
    lanes = bridge_gaps(join_lanes(fuse_lanes(std::move(lanes), cfg), cfg), cfg, allow_bridge);
    std::erase_if(lanes, [&](const MappedLane& l) { return polyline_length(l.points_local) < cfg.min_line_length_m; });
    return lanes;
}

}  // namespace host::mapper
