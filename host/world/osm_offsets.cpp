#include "host/world/osm_offsets.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "host/osm/osm.h"
#include "host/world/scene.h"

namespace host::world {

namespace {

struct TrueSeg {
    Eigen::Vector2d a, b;
    bool first = false, last = false;  // the first / last segment of its line (for the end slack)
    bool directed = false;             // matches only ways running its way
    int lanes = 0;
};

// The segments of the true lines, in a grid.
class TrueIndex {
public:
    void add(const CentrelineRoad& r, bool directed, int lanes) {
        const Polyline& c = r.centre_local;
        for (std::size_t i = 1; i < c.size(); ++i) {
            if ((c[i] - c[i - 1]).norm() < 1e-9) continue;
            segs_.push_back({c[i - 1], c[i], i == 1, i + 1 == c.size(), directed, lanes});
        }
    }
    void build() {
        std::vector<Eigen::Vector2d> lo, hi;
        for (const TrueSeg& s : segs_) lo.push_back(s.a.cwiseMin(s.b)), hi.push_back(s.a.cwiseMax(s.b));
        grid_ = BoxGrid(lo, hi, 16.0);
    }
    // The nearest segment within search_m whose direction fits d (unit), or -1.
    int nearest(const Eigen::Vector2d& p, const Eigen::Vector2d& d, const OffsetConfig& cfg, Eigen::Vector2d& q) const {
        const Eigen::Vector2d r(cfg.search_m, cfg.search_m);
        grid_.query(p - r, p + r, ids_);
        const double cos_max = std::cos(cfg.max_angle_deg * M_PI / 180.0);
        int best = -1;
        double best_d = cfg.search_m;
        for (int k : ids_) {
            const TrueSeg& s = segs_[static_cast<std::size_t>(k)];
            const Eigen::Vector2d e = s.b - s.a;
            const double len = e.norm(), c = e.dot(d) / len;
            if ((s.directed ? c : std::abs(c)) < cos_max) continue;
            const double t = (p - s.a).dot(e) / len;
            if ((s.first && t < -cfg.end_slack_m) || (s.last && t > len + cfg.end_slack_m)) continue;
            const Eigen::Vector2d qq = s.a + std::clamp(t, 0.0, len) / len * e;
            const double dist = (p - qq).norm();
            if (dist <= best_d) best_d = dist, best = k, q = qq;
        }
        return best;
    }
    const TrueSeg& seg(int k) const { return segs_[static_cast<std::size_t>(k)]; }

private:
    std::vector<TrueSeg> segs_;
    BoxGrid grid_;
    mutable std::vector<int> ids_;
};

int most_frequent(std::vector<int> v) {
    std::sort(v.begin(), v.end());
    int best = 0, best_n = 0;
    for (std::size_t i = 0; i < v.size();) {
        std::size_t j = i;
        while (j < v.size() && v[j] == v[i]) ++j;
        if (static_cast<int>(j - i) > best_n) best_n = static_cast<int>(j - i), best = v[i];
        i = j;
    }
    return best;
}

// Offsets, rotations and lane agreement of the samples of the ways for which pick(way) holds.
// Whether each way counts: enough of its samples matched.
std::vector<bool> counted_ways(std::size_t n_ways, const std::vector<OffsetSample>& samples, double min_share) {
    std::vector<int> all(n_ways, 0), matched(n_ways, 0);
    for (const OffsetSample& s : samples) {
        ++all[static_cast<std::size_t>(s.way)];
        matched[static_cast<std::size_t>(s.way)] += s.matched;
    }
    std::vector<bool> counts(n_ways, false);
    for (std::size_t w = 0; w < n_ways; ++w) counts[w] = all[w] > 0 && matched[w] >= min_share * all[w];
    return counts;
}

template <class Pick>
ClassOffsets class_offsets(const std::string& name, const std::vector<MeasuredWay>& ways,
                           const std::vector<bool>& counted, const std::vector<OffsetSample>& samples,
                           const Eigen::Vector2d& shift, Pick pick) {
    ClassOffsets c;
    c.highway = name;
    std::vector<bool> left_out(ways.size(), false);
    std::vector<double> raw, res, rot, signed_raw, signed_res;
    std::vector<std::vector<int>> lanes(ways.size());
    std::vector<bool> seen(ways.size(), false);
    for (const OffsetSample& s : samples) {
        const auto w = static_cast<std::size_t>(s.way);
        if (!pick(ways[w])) continue;
        if (!counted[w]) {
            left_out[w] = true;
            continue;
        }
        seen[w] = true;
        ++c.raw.samples;
        if (!s.matched) continue;
        ++c.raw.matched;
        const double r = s.lateral_m - s.normal.dot(shift);
        raw.push_back(std::abs(s.lateral_m)), res.push_back(std::abs(r)), rot.push_back(s.rotation_deg);
        signed_raw.push_back(s.lateral_m), signed_res.push_back(r);
        lanes[w].push_back(s.true_lanes);
    }
    for (std::size_t w = 0; w < ways.size(); ++w) {
        c.raw.ways += seen[w];
        c.ways_not_in_truth += left_out[w];
        if (lanes[w].empty()) continue;
        ++c.lanes.ways;
        if (!ways[w].lanes) {
            ++c.lanes.untagged;
            continue;
        }
        const int truth = most_frequent(lanes[w]);
        (*ways[w].lanes == truth ? c.lanes.agree : *ways[w].lanes > truth ? c.lanes.osm_more : c.lanes.osm_fewer) += 1;
    }
    c.residual.ways = c.raw.ways, c.residual.samples = c.raw.samples, c.residual.matched = c.raw.matched;
    auto fill = [&](OffsetStats& st, const std::vector<double>& a, const std::vector<double>& sg) {
        st.median_m = quantile(a, 0.5), st.p90_m = quantile(a, 0.9);
        st.max_m = a.empty() ? 0.0 : *std::max_element(a.begin(), a.end());
        double sum = 0;
        for (double v : sg) sum += v;
        st.mean_signed_m = sg.empty() ? 0.0 : sum / static_cast<double>(sg.size());
        st.median_rotation_deg = quantile(rot, 0.5);
    };
    fill(c.raw, raw, signed_raw);
    fill(c.residual, res, signed_res);
    return c;
}

}  // namespace

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const double x = std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(x));
    if (i + 1 >= v.size()) return v.back();
    return v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

TrueCentres true_centres(const hdmap::LaneGraph& graph, const LaneRoadsConfig& config) {
    LaneRoadsConfig by_direction = config;
    by_direction.same_direction_only = true;
    return {roads_from_lane_graph(graph, config), roads_from_lane_graph(graph, by_direction)};
}

TrueCentres true_centres(const std::vector<CentrelineRoad>& roads) { return {roads, roads}; }

std::vector<OffsetSample> measure_offsets(const std::vector<MeasuredWay>& ways, const TrueCentres& truth,
                                          const OffsetConfig& cfg,
                                          const std::function<bool(const Eigen::Vector2d&)>& keep) {
    if (!(cfg.step_m > 0 && cfg.search_m > 0 && cfg.max_angle_deg > 0 && cfg.max_angle_deg <= 90))
        throw Error("measure_offsets: need step_m > 0, search_m > 0, 0 < max_angle_deg <= 90");
    // Two-way ways against whole roads in either direction; one-way ways against the carriageways running their
    // way (a one-way road is its own carriageway, so it is in both lists).
    TrueIndex two_way, one_way;
    for (const CentrelineRoad& r : truth.roads) two_way.add(r, false, r.lanes());
    for (const CentrelineRoad& r : truth.carriageways) {
        const bool directed = r.oneway || r.lanes_backward == 0;
        one_way.add(r, directed, directed ? r.lanes_forward : r.lanes());
    }
    two_way.build();
    one_way.build();
    std::vector<OffsetSample> out;
    for (std::size_t w = 0; w < ways.size(); ++w) {
        const Polyline& line = ways[w].points_local;
        if (line.size() < 2 || length_m(line) < 1e-6) continue;
        const std::vector<double> s = arc_lengths(line);
        const int n = std::max(1, static_cast<int>(std::ceil(s.back() / cfg.step_m)));
        const TrueIndex& index = ways[w].oneway ? one_way : two_way;
        for (int k = 0; k <= n; ++k) {
            const double sk = s.back() * k / n;
            OffsetSample sm;
            sm.way = static_cast<int>(w);
            sm.p_local = point_at(line, s, sk);
            if (keep && !keep(sm.p_local)) continue;
            const Eigen::Vector2d d = tangent_at(line, s, sk);
            Eigen::Vector2d q;
            const int best = index.nearest(sm.p_local, d, cfg, q);
            if (best >= 0) {
                const TrueSeg& seg = index.seg(best);
                const Eigen::Vector2d e = (seg.b - seg.a).normalized();
                sm.matched = true;
                sm.normal = {-e.y(), e.x()};
                sm.lateral_m = (sm.p_local - q).dot(sm.normal);
                sm.rotation_deg = std::acos(std::min(1.0, std::abs(e.dot(d)))) * 180.0 / M_PI;
                sm.true_lanes = seg.lanes;
            }
            out.push_back(sm);
        }
    }
    return out;
}

Eigen::Vector2d fit_shift(const std::vector<OffsetSample>& samples) {
    int matched = 0;
    for (const OffsetSample& s : samples) matched += s.matched;
    Eigen::Vector2d shift = Eigen::Vector2d::Zero();
    if (matched < 10) return shift;
    // IRLS for the least absolute deviation; residuals under 5 cm weigh as 5 cm (the L1 kink).
    for (int it = 0; it < 50; ++it) {
        Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
        Eigen::Vector2d b = Eigen::Vector2d::Zero();
        for (const OffsetSample& s : samples) {
            if (!s.matched) continue;
            const double w = 1.0 / std::max(0.05, std::abs(s.lateral_m - s.normal.dot(shift)));
            a += w * s.normal * s.normal.transpose();
            b += w * s.lateral_m * s.normal;
        }
        a += 1e-9 * a.trace() * Eigen::Matrix2d::Identity();  // all normals parallel: the shift along the road is 0
        const double det = a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0);
        const Eigen::Vector2d next((a(1, 1) * b.x() - a(0, 1) * b.y()) / det,
                                   (-a(1, 0) * b.x() + a(0, 0) * b.y()) / det);
        const double step = (next - shift).norm();
        shift = next;
        if (step < 1e-5) break;
    }
    return shift;
}

OffsetReport report_offsets(const std::vector<MeasuredWay>& ways, const std::vector<OffsetSample>& samples,
                            const ReportConfig& cfg) {
    OffsetReport rep;
    const std::vector<bool> counted = counted_ways(ways.size(), samples, cfg.min_way_match_share);
    std::vector<OffsetSample> kept;
    for (const OffsetSample& s : samples)
        if (counted[static_cast<std::size_t>(s.way)]) kept.push_back(s);
    if (cfg.fit_shift) rep.shift_m = fit_shift(kept);
    std::set<std::string> names;
    for (const OffsetSample& s : samples) names.insert(ways[static_cast<std::size_t>(s.way)].highway);
    for (const std::string& name : names)
        rep.classes.push_back(class_offsets(name, ways, counted, samples, rep.shift_m,
                                            [&](const MeasuredWay& w) { return w.highway == name; }));
    rep.all = class_offsets("all", ways, counted, samples, rep.shift_m, [](const MeasuredWay&) { return true; });
    // Per way: its offset (median signed residual) and the spread of its samples about it.
    std::vector<std::vector<double>> res(ways.size());
    std::vector<std::vector<int>> lanes(ways.size());
    for (const OffsetSample& s : kept)
        if (s.matched) {
            res[static_cast<std::size_t>(s.way)].push_back(s.lateral_m - s.normal.dot(rep.shift_m));
            lanes[static_cast<std::size_t>(s.way)].push_back(s.true_lanes);
        }
    std::vector<double> offsets, deviations, steady;
    for (std::size_t w = 0; w < ways.size(); ++w) {
        const std::vector<double>& r = res[w];
        if (r.empty() || static_cast<int>(r.size()) < cfg.min_way_samples) continue;
        const double m = quantile(r, 0.5);
        const int usual = most_frequent(lanes[w]);
        offsets.push_back(std::abs(m));
        for (std::size_t i = 0; i < r.size(); ++i) {
            deviations.push_back(std::abs(r[i] - m));
            if (lanes[w][i] == usual) steady.push_back(std::abs(r[i] - m));
        }
    }
    WayOffsetStats& pw = rep.per_way;
    pw.ways = static_cast<int>(offsets.size());
    pw.offset_median_m = quantile(offsets, 0.5), pw.offset_p90_m = quantile(offsets, 0.9);
    pw.offset_max_m = offsets.empty() ? 0.0 : *std::max_element(offsets.begin(), offsets.end());
    pw.deviation_median_m = quantile(deviations, 0.5), pw.deviation_p90_m = quantile(deviations, 0.9);
    pw.steady_deviation_median_m = quantile(steady, 0.5), pw.steady_deviation_p90_m = quantile(steady, 0.9);
    return rep;
}

Eigen::Vector2d tile_local(const hdmap::AerialLanesTile& tile, const geo::LatLon& p) {
    const geo::LatLon c = tile.centre_wgs84();
    const double cos_lat = std::cos(tile.corner_sw.lat_deg * M_PI / 180.0);
    return {(p.lon_deg - c.lon_deg) * 111111.0 * cos_lat, (p.lat_deg - c.lat_deg) * 111111.0};
}

geo::LatLon tile_wgs84(const hdmap::AerialLanesTile& tile, const Eigen::Vector2d& p) {
    const geo::LatLon c = tile.centre_wgs84();
    const double cos_lat = std::cos(tile.corner_sw.lat_deg * M_PI / 180.0);
    return {c.lat_deg + p.y() / 111111.0, c.lon_deg + p.x() / 111111.0 / cos_lat};
}

std::vector<MeasuredWay> tile_osm_ways(const std::string& osm_path, const hdmap::AerialLanesTile& tile,
                                       const std::vector<std::string>& highway_classes) {
    const double half_w = 0.5 * tile.width_px * tile.m_per_px + 200.0,
                 half_h = 0.5 * tile.height_px * tile.m_per_px + 200.0;
    const geo::LatLon lo = tile_wgs84(tile, {-half_w, -half_h}), hi = tile_wgs84(tile, {half_w, half_h});
    osm::ReadOptions opt;
    opt.highway_classes = highway_classes;
    opt.bbox = osm::BBox{lo.lat_deg, lo.lon_deg, hi.lat_deg, hi.lon_deg};
    const osm::RoadSet set = osm::read_roads(osm_path, opt);
    std::vector<MeasuredWay> ways;
    for (const osm::Road& r : set.roads) {
        MeasuredWay w;
        w.way_id = r.way_id;
        w.highway = r.highway;
        w.lanes = r.lanes;
        for (const geo::LatLon& ll : r.geometry) w.points_local.push_back(tile_local(tile, ll));
        w.oneway = r.oneway == osm::Oneway::kForward || r.oneway == osm::Oneway::kBackward;
        if (r.oneway == osm::Oneway::kBackward) w.points_local = reversed(std::move(w.points_local));
        ways.push_back(std::move(w));
    }
    return ways;
}

}  // namespace host::world
