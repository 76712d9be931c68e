// Painted lines -> tracks. Every station of a chain casts a ray along its normal; the hits on the lines that run
// (anti)parallel give lateral offsets. A line piece belongs to the chain whose carriageway it lies closest to
// inside of, so parallel roads and crossing arms do not share lines. Hits closer than duplicate_merge_m on one
// cross-section are one line (copies of a line); tracks follow each line from station to station across gaps.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "host/lanelet/detail.h"

namespace host::lanelet::detail {

double Track::d_at(int station) const {
    if (station <= k.front()) return d.front();
    if (station >= k.back()) return d.back();
    const auto it = std::lower_bound(k.begin(), k.end(), station);
    const std::size_t j = static_cast<std::size_t>(it - k.begin());
    if (k[j] == station) return d[j];
    const double t = static_cast<double>(station - k[j - 1]) / (k[j] - k[j - 1]);
    return d[j - 1] + t * (d[j] - d[j - 1]);
}

namespace {

struct Segment {
    Eigen::Vector2d a, b;
    int boundary;
};

struct Hit {
    int chain, k;
    double d, score;  // score: distance outside the carriageway (negative inside); the owner has the lowest
    int segment;
};

struct Cluster {
    double d = 0, weight = 0;
    std::array<double, 8> votes{};
};

// Every line resampled to short segments, so that a long straight segment is not owned by one chain alone.
std::vector<Segment> segments_of(const hdmap::Map& lines) {
    std::vector<Segment> segs;
    for (std::size_t b = 0; b < lines.boundaries.size(); ++b) {
        const hdmap::Boundary& line = lines.boundaries[b];
        if (line.type == hdmap::BoundaryType::kNone || line.points_local.size() < 2) continue;
        const Polyline p = resample(dedupe(line.points_local), 2.0);
        for (std::size_t i = 1; i < p.size(); ++i) segs.push_back({p[i - 1], p[i], static_cast<int>(b)});
    }
    return segs;
}

// extra_m widens every ray beyond half the OSM width plus reach_margin_m (the re-centring's search).
std::vector<Hit> cast_rays(const Network& net, const std::vector<Segment>& segs, const LaneletConfig& cfg,
                           double extra_m = 0.0) {
    BoxGrid grid(16.0);
    for (std::size_t i = 0; i < segs.size(); ++i)
        grid.add(static_cast<int>(i), segs[i].a.cwiseMin(segs[i].b), segs[i].a.cwiseMax(segs[i].b));
    const double cos_max = std::cos(cfg.max_angle_deg * M_PI / 180.0);
    std::vector<Hit> hits;
    std::vector<int> ids;
    for (std::size_t c = 0; c < net.chains.size(); ++c) {
        const Chain& ch = net.chains[c];
        for (int k = 0; k < ch.stations(); ++k) {
            const double half = 0.5 * ch.attrs_at(k).width_m, reach = half + cfg.reach_margin_m + extra_m;
            const Eigen::Vector2d o = ch.ref[static_cast<std::size_t>(k)], n = ch.normal[static_cast<std::size_t>(k)];
            const Eigen::Vector2d p0 = o - reach * n, p1 = o + reach * n;
            grid.query(p0.cwiseMin(p1), p0.cwiseMax(p1), ids);
            for (int s : ids) {
                const Segment& sg = segs[static_cast<std::size_t>(s)];
                const Eigen::Vector2d e = sg.b - sg.a;
                const double len = e.norm();
                if (len < 1e-9 || std::abs(e.dot(ch.tangent[static_cast<std::size_t>(k)])) < cos_max * len) continue;
                double u = 0, t = 0;
                if (!ray_hits_segment(o, n, sg.a, sg.b, u, t) || std::abs(u) > reach) continue;
                hits.push_back({static_cast<int>(c), k, u, std::abs(u) - half, s});
            }
        }
    }
    return hits;
}

// Keeps the hits on segments that the hit's chain owns (the lowest score over all chains that hit it).
std::vector<Hit> owned(std::vector<Hit> hits, std::size_t n_segments) {
    std::vector<double> best(n_segments, std::numeric_limits<double>::infinity());
    std::vector<int> owner(n_segments, -1);
    for (const Hit& h : hits) {
        const auto s = static_cast<std::size_t>(h.segment);
        if (h.score < best[s]) best[s] = h.score, owner[s] = h.chain;
    }
    std::erase_if(hits, [&](const Hit& h) { return owner[static_cast<std::size_t>(h.segment)] != h.chain; });
    return hits;
}

std::vector<Cluster> clusters_at(std::vector<const Hit*>& at, const std::vector<Segment>& segs, const hdmap::Map& lines,
                                 const LaneletConfig& cfg) {
    std::sort(at.begin(), at.end(), [](const Hit* a, const Hit* b) { return a->d < b->d; });
    std::vector<Cluster> out;
    double first = 0;
    for (const Hit* h : at) {
        const hdmap::Boundary& line =
            lines.boundaries[static_cast<std::size_t>(segs[static_cast<std::size_t>(h->segment)].boundary)];
        const double w = std::max(1e-3, line.confidence);
        if (out.empty() || h->d - first >= cfg.duplicate_merge_m) out.emplace_back(), first = h->d;
        Cluster& c = out.back();
        c.d = (c.d * c.weight + h->d * w) / (c.weight + w);
        c.weight += w;
        c.votes[static_cast<std::size_t>(line.type)] += w * cfg.station_step_m;
    }
    return out;
}

hdmap::BoundaryType argmax(const std::array<double, 8>& votes) {
    return static_cast<hdmap::BoundaryType>(std::max_element(votes.begin(), votes.end()) - votes.begin());
}

// Follows the clusters from station to station: each continues the nearest open track within the gate.
std::vector<Track> follow(const std::vector<std::vector<Cluster>>& by_station, const LaneletConfig& cfg) {
    std::vector<Track> tracks;
    const int max_gap = static_cast<int>(std::lround(cfg.max_gap_m / cfg.station_step_m));
    for (int k = 0; k < static_cast<int>(by_station.size()); ++k) {
        const auto& cl = by_station[static_cast<std::size_t>(k)];
        struct Cand {
            double cost;
            std::size_t c, t;
        };
        std::vector<Cand> cands;
        for (std::size_t t = 0; t < tracks.size(); ++t) {
            const int gap = k - tracks[t].k1();
            if (gap > max_gap) continue;
            const double gate = cfg.track_gate_m + 0.03 * (gap - 1) * cfg.station_step_m;
            for (std::size_t c = 0; c < cl.size(); ++c) {
                const double cost = std::abs(cl[c].d - tracks[t].d.back());
                if (cost < gate) cands.push_back({cost, c, t});
            }
        }
        std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) { return a.cost < b.cost; });
        std::vector<bool> c_used(cl.size(), false), t_used(tracks.size(), false);
        for (const Cand& cd : cands) {
            if (c_used[cd.c] || t_used[cd.t]) continue;
            c_used[cd.c] = t_used[cd.t] = true;
            Track& tr = tracks[cd.t];
            tr.k.push_back(k), tr.d.push_back(cl[cd.c].d), tr.types.push_back(argmax(cl[cd.c].votes));
            for (std::size_t i = 0; i < 8; ++i) tr.votes[i] += cl[cd.c].votes[i];
        }
        for (std::size_t c = 0; c < cl.size(); ++c) {
            if (c_used[c]) continue;
            Track tr;
            tr.k = {k}, tr.d = {cl[c].d}, tr.types = {argmax(cl[c].votes)}, tr.votes = cl[c].votes;
            tracks.push_back(std::move(tr));
        }
    }
    return tracks;
}

void append(Track& a, const Track& b) {
    a.k.insert(a.k.end(), b.k.begin(), b.k.end());
    a.d.insert(a.d.end(), b.d.begin(), b.d.end());
    a.types.insert(a.types.end(), b.types.begin(), b.types.end());
    for (std::size_t i = 0; i < 8; ++i) a.votes[i] += b.votes[i];
}

// A line missing for longer than max_gap_m (worn paint, a missed detection) is one line again where its two
// pieces are in line; the nearest such successor is taken, so parallel lines are not crossed.
void link_pieces(std::vector<Track>& tracks, const LaneletConfig& cfg) {
    const int max_gap = static_cast<int>(std::lround(cfg.max_link_gap_m / cfg.station_step_m));
    std::sort(tracks.begin(), tracks.end(), [](const Track& a, const Track& b) { return a.k0() < b.k0(); });
    for (bool changed = true; changed;) {
        changed = false;
        for (std::size_t a = 0; a < tracks.size() && !changed; ++a) {
            std::size_t best = tracks.size();
            double best_cost = cfg.link_gate_m;
            for (std::size_t b = 0; b < tracks.size(); ++b) {
                const int gap = tracks[b].k0() - tracks[a].k1();
                if (b == a || gap <= 0 || gap > max_gap) continue;
                const double cost = std::abs(tracks[b].d.front() - tracks[a].d.back());
                if (cost < best_cost) best_cost = cost, best = b;
            }
            if (best == tracks.size()) continue;
            append(tracks[a], tracks[best]);
            tracks.erase(tracks.begin() + static_cast<std::ptrdiff_t>(best));
            changed = true;
        }
    }
}

// The hits of each chain at each of its stations ([chain][station]).
std::vector<std::vector<std::vector<const Hit*>>> hits_by_station(const Network& net, const std::vector<Hit>& hits) {
    std::vector<std::vector<std::vector<const Hit*>>> at(net.chains.size());
    for (std::size_t c = 0; c < net.chains.size(); ++c)
        at[c].resize(static_cast<std::size_t>(net.chains[c].stations()));
    for (const Hit& h : hits) at[static_cast<std::size_t>(h.chain)][static_cast<std::size_t>(h.k)].push_back(&h);
    return at;
}

// The shift s (left positive, |s| <= max_m) that puts the most of a cross-section's lines within `inside` of the
// shifted centre; of the shifts that do, the smallest: a road whose paint lies within its carriageway stays put.
double best_shift(const std::vector<Cluster>& lines, double inside, double max_m) {
    constexpr double kStep = 0.25;
    const int n = static_cast<int>(std::floor(max_m / kStep));
    int best = -1;
    double shift = 0.0;
    for (int i = 0; i <= 2 * n; ++i) {
        const double s = (i % 2 ? 1.0 : -1.0) * ((i + 1) / 2) * kStep;  // 0, +step, -step, +2 step, ...
        int count = 0;
        for (const Cluster& c : lines) count += std::abs(c.d - s) <= inside;
        if (count > best) best = count, shift = s;
    }
    return shift;
}

// Moving median over 2 * half + 1 values (the window shrinks at the ends).
std::vector<double> moving_median(const std::vector<double>& v, int half) {
    std::vector<double> out(v.size()), w;
    const int n = static_cast<int>(v.size());
    for (int i = 0; i < n; ++i) {
        w.assign(v.begin() + std::max(0, i - half), v.begin() + std::min(n, i + half + 1));
        std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
        out[static_cast<std::size_t>(i)] = w[w.size() / 2];
    }
    return out;
}

// Where a road meets a junction the kerb turns round the corner, and a line the network draws there bends with it;
// followed as a track, such a tail pulls the lane's side sideways by up to a metre, runs the lane on into the
// junction, and tilts the end direction that the junction lanelets leave along (on the demo the lanes ran 0.6-0.8 m
// too far into the junctions, 2-3 m at its big crossing). Within the junction zone (junction_trim_m plus
// max_unpainted_end_m of the chain's end at a junction), a track is cut where its offset leaves the median of its
// previous junction_tail_window_m by more than junction_tail_dev_m, if that is within junction_tail_max_m of its
// end (farther back it is the road bending under a smoothed reference line); beyond its new end it keeps its last
// offset (Track::d_at), and the lanes end where the paint does (extent in sections.cpp).
void trim_junction_tails(std::vector<Track>& tracks, const Chain& ch, const Network& net, const LaneletConfig& cfg) {
    if (cfg.junction_tail_dev_m <= 0) return;
    const double step = cfg.station_step_m;
    const int last = ch.stations() - 1;
    const int window = std::max(2, static_cast<int>(std::lround(cfg.junction_tail_window_m / step)));
    for (const bool at_end : {false, true}) {
        const int v = at_end ? ch.v_end : ch.v_start;
        if (v < 0 || net.vertices[static_cast<std::size_t>(v)].arms.size() < 2) continue;  // dead ends keep theirs
        // Not at a ring: a ring's own lines curve all along, and an arm's lines flare into the ring by design.
        bool ring = false;
        for (const auto& [c2, e2] : net.vertices[static_cast<std::size_t>(v)].arms) {
            const Chain& o = net.chains[static_cast<std::size_t>(c2)];
            ring = ring || o.attrs_at(e2 ? o.stations() - 1 : 0).roundabout;
        }
        if (ring) continue;
        const int zone = static_cast<int>(std::ceil((junction_trim_m(net, v, cfg) + cfg.max_unpainted_end_m) / step));
        for (Track& t : tracks) {
            const int n = static_cast<int>(t.k.size());
            // i runs from the chain's inside toward this end; idx(i) is the i-th station from the inside.
            auto idx = [&](int i) { return static_cast<std::size_t>(at_end ? i : n - 1 - i); };
            auto in_zone = [&](int i) {
                const int k = t.k[idx(i)];
                return at_end ? k > last - zone : k < zone;
            };
            int first_in = n;
            for (int i = 0; i < n; ++i)
                if (in_zone(i)) {
                    first_in = i;
                    break;
                }
            if (first_in < window || first_in >= n) continue;  // too short a stretch to judge, or not near
            std::vector<double> w;
            for (int i = first_in - window; i < first_in; ++i) w.push_back(t.d[idx(i)]);
            std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(w.size() / 2), w.end());
            const double ref = w[w.size() / 2];
            int cut = n;
            for (int i = first_in; i < n; ++i)
                if (std::abs(t.d[idx(i)] - ref) > cfg.junction_tail_dev_m) {
                    cut = i;
                    break;
                }
            if (cut == n) continue;
            // Only a tail: a line that leaves its course farther from its end follows the road (a bend the reference
            // line smooths over), not a corner.
            if (std::abs(t.k[idx(n - 1)] - t.k[idx(cut)]) * step > cfg.junction_tail_max_m) continue;
            // Keep stations [0, cut) from the inside.
            const std::size_t keep = static_cast<std::size_t>(cut);
            if (at_end) {
                t.k.resize(keep), t.d.resize(keep), t.types.resize(keep);
            } else {
                t.k.erase(t.k.begin(), t.k.end() - static_cast<std::ptrdiff_t>(keep));
                t.d.erase(t.d.begin(), t.d.end() - static_cast<std::ptrdiff_t>(keep));
                t.types.erase(t.types.begin(), t.types.end() - static_cast<std::ptrdiff_t>(keep));
            }
        }
    }
}

}  // namespace

int recentre_chains(Network& net, const hdmap::Map& lines, const LaneletConfig& cfg) {
    if (cfg.recentre_max_m <= 0) return 0;
    const std::vector<Segment> segs = segments_of(lines);
    const std::vector<Hit> hits = owned(cast_rays(net, segs, cfg, cfg.recentre_max_m), segs.size());
    auto at = hits_by_station(net, hits);
    const int half_window = static_cast<int>(std::lround(0.5 * cfg.recentre_window_m / cfg.station_step_m));
    const int half_smooth = static_cast<int>(std::lround(0.5 * cfg.reference_smoothing_m / cfg.station_step_m));
    int moved = 0;
    for (std::size_t c = 0; c < net.chains.size(); ++c) {
        Chain& ch = net.chains[c];
        std::vector<double> shift(static_cast<std::size_t>(ch.stations()), 0.0);
        for (int k = 0; k < ch.stations(); ++k) {
            const double inside = 0.5 * ch.attrs_at(k).width_m + cfg.recentre_inside_m;
            shift[static_cast<std::size_t>(k)] = best_shift(
                clusters_at(at[c][static_cast<std::size_t>(k)], segs, lines, cfg), inside, cfg.recentre_max_m);
        }
        // A median first, so that a stray line over a few stations moves nothing; then the moving average of the
        // reference line, so that the shift turns as smoothly as the stations' normals.
        shift = moving_median(shift, half_window);
        const std::vector<double> raw = shift;
        for (int k = 0; k < ch.stations(); ++k) {
            const int a = std::max(0, k - half_smooth), b = std::min(ch.stations() - 1, k + half_smooth);
            const int r = std::min(k - a, b - k);  // symmetric, so that the ends keep their own value
            double sum = 0;
            for (int j = k - r; j <= k + r; ++j) sum += raw[static_cast<std::size_t>(j)];
            shift[static_cast<std::size_t>(k)] = sum / (2 * r + 1);
        }
        bool any = false;
        for (int k = 0; k < ch.stations(); ++k) {
            const double s = shift[static_cast<std::size_t>(k)];
            if (s == 0.0) continue;
            ch.ref[static_cast<std::size_t>(k)] += s * ch.normal[static_cast<std::size_t>(k)];
            any = true;
        }
        moved += any;
    }
    return moved;
}

std::vector<std::vector<Track>> find_tracks(const Network& net, const hdmap::Map& lines, const LaneletConfig& cfg,
                                            std::vector<bool>* used) {
    const std::vector<Segment> segs = segments_of(lines);
    const std::vector<Hit> hits = owned(cast_rays(net, segs, cfg), segs.size());
    std::vector<bool> line_used(lines.boundaries.size(), false);
    auto at = hits_by_station(net, hits);
    for (const Hit& h : hits)
        line_used[static_cast<std::size_t>(segs[static_cast<std::size_t>(h.segment)].boundary)] = true;
    std::vector<std::vector<Track>> out(net.chains.size());
    for (std::size_t c = 0; c < net.chains.size(); ++c) {
        std::vector<std::vector<Cluster>> by_station;
        for (auto& hs : at[c]) by_station.push_back(clusters_at(hs, segs, lines, cfg));
        std::vector<Track> tracks = follow(by_station, cfg);
        link_pieces(tracks, cfg);
        trim_junction_tails(tracks, net.chains[c], net, cfg);
        for (Track& t : tracks) {
            t.support_m = static_cast<double>(t.k.size()) * cfg.station_step_m;
            t.type = argmax(t.votes);
        }
        std::erase_if(tracks, [&](const Track& t) { return t.support_m < cfg.min_track_m; });
        out[c] = std::move(tracks);
    }
    if (used) *used = std::move(line_used);
    return out;
}

}  // namespace host::lanelet::detail
