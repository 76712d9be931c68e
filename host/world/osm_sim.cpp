#include "host/world/osm_sim.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "host/world/rng.h"

namespace host::world {

namespace {

Eigen::Vector2d unit_vector(Rng& rng) {
    const double a = rng.uniform(0, 2 * M_PI);
    return {std::cos(a), std::sin(a)};
}

// A log-normal draw given its median and 90th percentile (z_0.9 = 1.2816); 0 for a zero median.
double log_normal(Rng& rng, double median, double p90) {
    if (median <= 0) return 0.0;
    return median * std::exp(std::log(p90 / median) / 1.2815515655446004 * rng.normal());
}

// The drift of one way: an AR(1) sequence (stationary, standard deviation sigma) at knots every step_m,
// correlation exp(-step / correlation) from knot to knot.
std::vector<double> drift_knots(Rng& rng, double length_m, double sigma, const OsmErrorConfig& cfg) {
    const auto n = static_cast<std::size_t>(std::ceil(length_m / cfg.drift_step_m)) + 2;
    const double rho = std::exp(-cfg.drift_step_m / cfg.drift_correlation_m), innovation = std::sqrt(1 - rho * rho);
    std::vector<double> k(n);
    k[0] = sigma * rng.normal();
    for (std::size_t i = 1; i < n; ++i) k[i] = rho * k[i - 1] + innovation * sigma * rng.normal();
    return k;
}

double drift_at(const std::vector<double>& knots, double s_m, double step_m) {
    const double x = s_m / step_m;
    const auto i = std::min(static_cast<std::size_t>(std::max(0.0, std::floor(x))), knots.size() - 2);
    const double t = std::clamp(x - static_cast<double>(i), 0.0, 1.0);
    return (1 - t) * knots[i] + t * knots[i + 1];
}

void check(const OsmErrorConfig& cfg) {
    if (!(cfg.offset_min_m >= 0 && cfg.offset_max_m >= cfg.offset_min_m))
        throw Error("simulate_osm: need 0 <= offset_min_m <= offset_max_m");
    if (!(cfg.way_offset_median_m >= 0 && cfg.way_offset_p90_m >= cfg.way_offset_median_m &&
          cfg.drift_sigma_median_m >= 0 && cfg.drift_sigma_p90_m >= cfg.drift_sigma_median_m))
        throw Error(
            "simulate_osm: need 0 <= way_offset_median_m <= way_offset_p90_m and 0 <= drift_sigma_median_m <= "
            "drift_sigma_p90_m");
    if (!(cfg.shift_max_m >= 0 && cfg.drift_correlation_m > 0 && cfg.drift_step_m > 0 && cfg.junction_blend_m > 0))
        throw Error("simulate_osm: need shift_max_m >= 0 and drift_correlation_m, drift_step_m, junction_blend_m > 0");
    if (!(cfg.simplify_min_m >= 0 && cfg.simplify_max_m >= cfg.simplify_min_m && cfg.max_node_spacing_m > 1))
        throw Error("simulate_osm: need 0 <= simplify_min_m <= simplify_max_m and max_node_spacing_m > 1");
}

// Keeps a displacement's magnitude inside [lo, hi] (a blend of two displacements can be shorter than both).
Eigen::Vector2d clamp_magnitude(Eigen::Vector2d d, const Eigen::Vector2d& fallback_dir, double lo, double hi) {
    const double m = d.norm();
    if (m < 1e-9) return lo * fallback_dir;
    if (m < lo) d *= lo / m;
    if (m > hi) d *= hi / m;
    return d;
}

OsmTags way_tags(const CentrelineRoad& r, int index) {
    OsmTags t{{"highway", r.highway}, {"lanes", std::to_string(r.lanes())}};
    if (r.oneway || r.roundabout) t.emplace_back("oneway", "yes");
    if (r.roundabout) t.emplace_back("junction", "roundabout");
    if (!r.oneway && !r.roundabout && r.lanes() > 2) {
        t.emplace_back("lanes:forward", std::to_string(r.lanes_forward));
        t.emplace_back("lanes:backward", std::to_string(r.lanes_backward));
    }
    if (!r.roundabout) t.emplace_back("name", "Street " + std::to_string(index + 1));
    t.emplace_back("sio:simulated", "yes");
    return t;
}

}  // namespace

SimulatedOsm simulate_osm(const std::vector<CentrelineRoad>& roads, const std::vector<Eigen::Vector2d>& junctions,
                          const OsmErrorConfig& cfg) {
    check(cfg);
    SimulatedOsm osm;
    // One shift for the region (its own stream: the per-way draws do not depend on it), then the junction nodes.
    Rng srng(hash_seed(cfg.seed, {200}));
    const Eigen::Vector2d shift = srng.uniform(0, cfg.shift_max_m) * unit_vector(srng);
    osm.shift_m = shift;
    Rng jrng(hash_seed(cfg.seed, {201}));
    std::vector<Eigen::Vector2d> jdisp;
    for (std::size_t j = 0; j < junctions.size(); ++j) {
        const Eigen::Vector2d u = unit_vector(jrng);
        jdisp.push_back(clamp_magnitude(shift + log_normal(jrng, cfg.way_offset_median_m, cfg.way_offset_p90_m) * u, u,
                                        cfg.offset_min_m, cfg.offset_max_m));
        osm.nodes.push_back({static_cast<std::int64_t>(j) + 1, junctions[j] + jdisp.back(), jdisp.back().norm(), {}});
    }
    std::vector<bool> junction_used(junctions.size(), false);
    for (std::size_t r = 0; r < roads.size(); ++r) {
        const CentrelineRoad& road = roads[r];
        if (road.centre_local.size() < 2 || length_m(road.centre_local) < 1.0) continue;
        Rng rng(hash_seed(cfg.seed, {202, r}));
        const Polyline truth = resample(road.centre_local, 1.0);
        const std::vector<double> s = arc_lengths(truth);
        const std::vector<Eigen::Vector2d> n = left_normals(truth);
        const double L = s.back();
        const double m0 = log_normal(rng, cfg.way_offset_median_m, cfg.way_offset_p90_m), sign = rng.sign();
        const std::vector<double> knots =
            drift_knots(rng, L, log_normal(rng, cfg.drift_sigma_median_m, cfg.drift_sigma_p90_m), cfg);
        auto junction = [&](int j) { return j >= 0 && static_cast<std::size_t>(j) < junctions.size(); };
        Polyline moved(truth.size());
        std::vector<double> err(truth.size());
        for (std::size_t i = 0; i < truth.size(); ++i) {
            Eigen::Vector2d d = shift + (sign * m0 + drift_at(knots, s[i], cfg.drift_step_m)) * n[i];
            // Ways share their junction node, so near it the error becomes the node's.
            for (auto [j, dist] : {std::pair{road.from_junction, s[i]}, std::pair{road.to_junction, L - s[i]}}) {
                if (!junction(j) || dist >= cfg.junction_blend_m) continue;
                const double w = 1.0 - dist / cfg.junction_blend_m;
                d = (1 - w) * d + w * jdisp[static_cast<std::size_t>(j)];
            }
            d = clamp_magnitude(d, sign * n[i], cfg.offset_min_m, cfg.offset_max_m);
            moved[i] = truth[i] + d;
            err[i] = d.norm();
        }
        // Simplify (on the displaced line, as a mapper traces it), then split over-long segments at samples.
        const double eps = rng.uniform(cfg.simplify_min_m, cfg.simplify_max_m);
        const Polyline kept_pts = douglas_peucker(moved, eps);
        std::vector<std::size_t> kept;
        for (std::size_t i = 0, k = 0; i < moved.size() && k < kept_pts.size(); ++i)
            if ((moved[i] - kept_pts[k]).squaredNorm() < 1e-18) kept.push_back(i), ++k;
        std::vector<std::size_t> idx;
        for (std::size_t k = 0; k < kept.size(); ++k) {
            if (k > 0) {
                const double gap = s[kept[k]] - s[kept[k - 1]];
                const int parts = static_cast<int>(std::ceil(gap / cfg.max_node_spacing_m));
                for (int p = 1; p < parts; ++p)
                    idx.push_back(kept[k - 1] + static_cast<std::size_t>(std::lround((kept[k] - kept[k - 1]) * p /
                                                                                     static_cast<double>(parts))));
            }
            idx.push_back(kept[k]);
        }
        OsmWay way;
        way.id = static_cast<std::int64_t>(osm.ways.size()) + 1;
        way.tags = way_tags(road, static_cast<int>(r));
        way.source_road = static_cast<int>(r);
        for (std::size_t k = 0; k < idx.size(); ++k) {
            const bool first = k == 0, last = k + 1 == idx.size();
            const int j = first ? road.from_junction : (last ? road.to_junction : -1);
            if (junction(j)) {
                way.node_ids.push_back(j + 1);
                junction_used[static_cast<std::size_t>(j)] = true;
                continue;
            }
            OsmNode node{static_cast<std::int64_t>(osm.nodes.size()) + 1, moved[idx[k]], err[idx[k]], {}};
            if ((first || last) && !road.roundabout && (junction(road.from_junction) || junction(road.to_junction)))
                node.tags.emplace_back("highway", "turning_circle");  // a dead end: the turning circle's node
            way.node_ids.push_back(node.id);
            osm.nodes.push_back(std::move(node));
        }
        osm.ways.push_back(std::move(way));
    }
    return osm;
}

std::string to_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                       const std::string& comment) {
    std::ostringstream os;
    os << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    std::string safe = comment;
    for (std::size_t p; (p = safe.find("--")) != std::string::npos;) safe.replace(p, 2, "- ");
    os << "<!-- " << safe << " -->\n<osm version=\"0.6\" generator=\"sio-world\">\n";
    auto escape = [](const std::string& v) {
        std::string out;
        for (char c : v) {
            if (c == '&')
                out += "&amp;";
            else if (c == '<')
                out += "&lt;";
            else if (c == '>')
                out += "&gt;";
            else if (c == '"')
                out += "&quot;";
            else
                out += c;
        }
        return out;
    };
    os << std::setprecision(10);
    for (const OsmNode& n : osm.nodes) {
        const geo::LatLon ll = to_wgs84(n.p_local);
        os << "  <node id=\"" << n.id << "\" version=\"1\" lat=\"" << ll.lat_deg << "\" lon=\"" << ll.lon_deg << "\"";
        if (n.tags.empty()) {
            os << "/>\n";
            continue;
        }
        os << ">\n";
        for (const auto& [k, v] : n.tags) os << "    <tag k=\"" << escape(k) << "\" v=\"" << escape(v) << "\"/>\n";
        os << "  </node>\n";
    }
    for (const OsmWay& w : osm.ways) {
        os << "  <way id=\"" << w.id << "\" version=\"1\">\n";
        for (std::int64_t id : w.node_ids) os << "    <nd ref=\"" << id << "\"/>\n";
        for (const auto& [k, v] : w.tags) os << "    <tag k=\"" << escape(k) << "\" v=\"" << escape(v) << "\"/>\n";
        os << "  </way>\n";
    }
    os << "</osm>\n";
    return os.str();
}

void write_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                   const std::string& comment, const std::string& path) {
    std::ofstream f(path);
    f << to_osm_xml(osm, to_wgs84, comment);
    if (!f) throw Error(path + ": cannot write");
}

}  // namespace host::world
