// Scoring built lanelets against a true lane map (score.h).
#include "host/lanelet/score.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "host/hdmap/map.h"
#include "host/hdmap/reach.h"
#include "host/lanelet/geometry.h"
#include "host/lanelet/lanelet.h"

namespace host::lanelet {
namespace {

using detail::Polyline;

// Segments of a set of centre lines in a grid: which lanes run through a point, in which direction.
class Coverage {
public:
    Coverage(const std::vector<Polyline>& lines, const ScoreConfig& cfg) : lines_(lines), cfg_(cfg) {
        for (std::size_t l = 0; l < lines.size(); ++l)
            for (std::size_t i = 1; i < lines[l].size(); ++i) {
                segs_.push_back({static_cast<int>(l), static_cast<int>(i)});
                const Eigen::Vector2d pad(cfg.match_m, cfg.match_m);
                grid_.add(static_cast<int>(segs_.size()) - 1, lines[l][i - 1].cwiseMin(lines[l][i]) - pad,
                          lines[l][i - 1].cwiseMax(lines[l][i]) + pad);
            }
    }
    // Lanes within match_m of p running along dir (unit) within the angle.
    std::vector<int> at(const Eigen::Vector2d& p, const Eigen::Vector2d& dir) const {
        grid_.query(p, p, ids_);
        std::vector<int> out;
        const double cos_max = std::cos(cfg_.max_angle_deg * M_PI / 180.0);
        for (int s : ids_) {
            const auto [l, i] = segs_[static_cast<std::size_t>(s)];
            const Eigen::Vector2d a = lines_[static_cast<std::size_t>(l)][static_cast<std::size_t>(i) - 1];
            const Eigen::Vector2d b = lines_[static_cast<std::size_t>(l)][static_cast<std::size_t>(i)];
            const Eigen::Vector2d e = b - a;
            const double len2 = e.squaredNorm();
            if (len2 < 1e-18 || e.dot(dir) < cos_max * std::sqrt(len2)) continue;
            const double t = std::clamp((p - a).dot(e) / len2, 0.0, 1.0);
            if ((a + t * e - p).norm() <= cfg_.match_m) out.push_back(l);
        }
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
        return out;
    }

private:
    const std::vector<Polyline>& lines_;
    const ScoreConfig& cfg_;
    std::vector<std::pair<int, int>> segs_;
    detail::BoxGrid grid_{16.0};
    mutable std::vector<int> ids_;
};

struct Sample {
    Eigen::Vector2d p, dir;
};

std::vector<Sample> samples_of(const Polyline& line, double step) {
    std::vector<Sample> out;
    const Polyline r = detail::resample(line, step);
    const std::vector<Eigen::Vector2d> t = detail::tangents(r);
    for (std::size_t i = 0; i < r.size(); ++i) out.push_back({r[i], t[i]});
    return out;
}

// The sample about probe_m inside the line from its start (or end), at most a fifth of the way in.
const Sample& probe(const std::vector<Sample>& s, bool at_end, double probe_m, double step) {
    const auto n = static_cast<std::ptrdiff_t>(s.size());
    const auto k = std::min<std::ptrdiff_t>(static_cast<std::ptrdiff_t>(std::lround(probe_m / step)), n / 5);
    return s[static_cast<std::size_t>(at_end ? n - 1 - k : k)];
}

// The share of each line's samples covered by the other set.
std::vector<double> covered_share(const std::vector<Polyline>& lines, const Coverage& other, double step) {
    std::vector<double> share(lines.size(), 0.0);
    for (std::size_t l = 0; l < lines.size(); ++l) {
        if (lines[l].size() < 2) continue;
        const std::vector<Sample> s = samples_of(lines[l], step);
        int hit = 0;
        for (const Sample& x : s) hit += !other.at(x.p, x.dir).empty();
        share[l] = static_cast<double>(hit) / static_cast<double>(s.size());
    }
    return share;
}

std::vector<int> within_hops(const hdmap::Map& m, int from, int hops) {
    std::vector<int> frontier{from}, all{from};
    for (int h = 0; h < hops; ++h) {
        std::vector<int> next;
        for (int l : frontier)
            for (int s : m.lanes[static_cast<std::size_t>(l)].successors)
                if (std::find(all.begin(), all.end(), s) == all.end()) all.push_back(s), next.push_back(s);
        frontier = std::move(next);
    }
    return all;
}

}  // namespace

namespace {

// What the scores share: the true lanes' samples and how much of each the built lanes cover.
struct Matching {
    std::vector<std::vector<Sample>> ts;  // samples of the true lanes scored (empty: not scored)
    std::vector<double> share;            // covered share per true lane
};

// Successor pairs: a built lane at A's end reaches one at B's start within max_hops.
void score_pairs(const hdmap::Map& truth, const hdmap::Map& built, const Coverage& cov, const Matching& mt,
                 const ScoreConfig& cfg, Score& sc) {
    for (std::size_t a = 0; a < truth.lanes.size(); ++a) {
        if (mt.ts[a].empty()) continue;
        const Sample& pa = probe(mt.ts[a], true, cfg.end_probe_m, cfg.sample_m);
        const std::vector<int> from = cov.at(pa.p, pa.dir);
        for (int b : truth.lanes[a].successors) {
            if (b < 0 || static_cast<std::size_t>(b) >= mt.ts.size() || mt.ts[static_cast<std::size_t>(b)].empty())
                continue;
            ++sc.true_pairs;
            const Sample& pb = probe(mt.ts[static_cast<std::size_t>(b)], false, cfg.end_probe_m, cfg.sample_m);
            const std::vector<int> to = cov.at(pb.p, pb.dir);
            bool found = false;
            for (int f : from) {
                const std::vector<int> near = within_hops(built, f, cfg.max_hops);
                for (int t : to) found = found || std::find(near.begin(), near.end(), t) != near.end();
            }
            sc.pairs_found += found;
            if (!found) sc.missing_pairs.push_back({static_cast<int>(a), b});
        }
    }
}

// Routes: every lane B the truth reaches from A; found where a built lane at A's middle reaches one at B's.
void score_routes(const hdmap::Map& truth, const hdmap::Map& built, const Coverage& cov, const Matching& mt,
                  const ScoreConfig& cfg, Score& sc) {
    const auto& ts = mt.ts;
    std::vector<std::vector<int>> mid(truth.lanes.size());
    for (std::size_t l = 0; l < truth.lanes.size(); ++l)
        if (!ts[l].empty()) mid[l] = cov.at(ts[l][ts[l].size() / 2].p, ts[l][ts[l].size() / 2].dir);
    std::vector<std::size_t> sources;
    for (std::size_t l = 0; l < truth.lanes.size(); ++l)
        if (!ts[l].empty()) sources.push_back(l);
    sources = hdmap::evenly_spaced_lanes(std::move(sources), cfg.max_route_sources);
    sc.route_sources = static_cast<int>(sources.size());
    // 64 sources a pass (hdmap::reach_masks): bit k of t_reach[l] is source k's truth reaching l, of b_reach[l]
    // a built lane at its middle reaching l.
    const hdmap::LaneDigraph truth_graph = hdmap::lane_digraph(truth), built_graph = hdmap::lane_digraph(built);
    std::vector<uint64_t> t_reach, b_reach;
    std::vector<std::vector<int32_t>> t_seeds, b_seeds;
    for (std::size_t first = 0; first < sources.size(); first += 64) {
        const std::size_t count = std::min<std::size_t>(64, sources.size() - first);
        t_seeds.assign(count, {});
        b_seeds.assign(count, {});
        for (std::size_t k = 0; k < count; ++k) {
            t_seeds[k] = {static_cast<int32_t>(sources[first + k])};
            b_seeds[k].assign(mid[sources[first + k]].begin(), mid[sources[first + k]].end());
        }
        hdmap::reach_masks(truth_graph, t_seeds, hdmap::SeedMode::kSeedsReached, t_reach);
        hdmap::reach_masks(built_graph, b_seeds, hdmap::SeedMode::kSeedsReached, b_reach);
        for (std::size_t k = 0; k < count; ++k) {
            const std::size_t a = sources[first + k];
            const uint64_t bit = uint64_t{1} << k;
            for (std::size_t b = 0; b < truth.lanes.size(); ++b) {
                if (b == a || !(t_reach[b] & bit) || ts[b].empty()) continue;
                ++sc.routes;
                const bool found = std::any_of(mid[b].begin(), mid[b].end(), [&](int x) {
                    return (b_reach[static_cast<std::size_t>(x)] & bit) != 0;
                });
                sc.routes_found += found;
                if (mt.share[a] >= cfg.min_share && mt.share[b] >= cfg.min_share)
                    ++sc.routes_matched, sc.routes_matched_found += found;
            }
        }
    }
}

}  // namespace

Score score_lanelets(const hdmap::Map& truth, const hdmap::Map& built, const ScoreConfig& cfg) {
    Score sc;
    std::vector<Polyline> tc(truth.lanes.size()), bc(built.lanes.size());
    for (std::size_t l = 0; l < truth.lanes.size(); ++l)
        if (cfg.kinds.empty() || std::find(cfg.kinds.begin(), cfg.kinds.end(), truth.lanes[l].kind) != cfg.kinds.end())
            tc[l] = lane_centerline(truth, truth.lanes[l]);
    for (std::size_t l = 0; l < built.lanes.size(); ++l) bc[l] = lane_centerline(built, built.lanes[l]);
    const Coverage built_cov(bc, cfg), true_cov(tc, cfg);
    Matching mt;
    mt.share = covered_share(tc, built_cov, cfg.sample_m);
    mt.ts.resize(truth.lanes.size());
    for (std::size_t l = 0; l < truth.lanes.size(); ++l) {
        if (tc[l].size() < 2) continue;
        mt.ts[l] = samples_of(tc[l], cfg.sample_m);
        ++sc.true_lanes;
        const bool ok = mt.share[l] >= cfg.min_share;
        sc.matched_lanes += ok;
        if (!ok) sc.unmatched.push_back(static_cast<int>(l));
        if (truth.lanes[l].is_intersection) ++sc.true_junction_lanes, sc.matched_junction_lanes += ok;
    }
    const std::vector<double> bshare = covered_share(bc, true_cov, cfg.sample_m);
    for (std::size_t l = 0; l < bc.size(); ++l)
        if (bc[l].size() >= 2) ++sc.built_lanes, sc.built_matched += bshare[l] >= cfg.min_share;
    score_pairs(truth, built, built_cov, mt, cfg, sc);
    score_routes(truth, built, built_cov, mt, cfg, sc);
    return sc;
}

std::string to_string(const Score& s) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "lanes %d/%d (%.1f %%; junction lanes %d/%d), built lanes matched %d/%d (%.1f %%), successor pairs "
                  "%d/%d (%.1f %%), routes %lld/%lld (%.1f %%; between matched lanes %.1f %%)",
                  s.matched_lanes, s.true_lanes, 100 * s.lane_share(), s.matched_junction_lanes, s.true_junction_lanes,
                  s.built_matched, s.built_lanes, 100 * s.built_share(), s.pairs_found, s.true_pairs,
                  100 * s.pair_share(), s.routes_found, s.routes, 100 * s.route_share(), 100 * s.matched_route_share());
    return buf;
}

}  // namespace host::lanelet
