// Tracks + OSM tags -> pieces. At every station the tracks alive there, less those closer than a minimum lane
// width to a longer one, form the cross-section; stretches of one cross-section shorter than min_piece_m join a
// neighbour; each stretch is a piece with one layout (which slots, which lanes, which way each lane runs).
// Neighbouring pieces are snapped at their shared station so that continuing lanes share both end points.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "host/lanelet/detail.h"

namespace host::lanelet::detail {
namespace {

using hdmap::BoundaryType;

// Where a slot lies: a track, a fraction between two tracks, an offset from one track, or from the chain.
struct SlotDef {
    int track = -1;
    int a = -1, b = -1;
    double f = 0.0, off = 0.0;
    BoundaryType type = BoundaryType::kNone;
    double d_at(const std::vector<Track>& t, int k) const {
        if (track >= 0) return t[static_cast<std::size_t>(track)].d_at(k);
        if (a >= 0 && b >= 0) {
            const double da = t[static_cast<std::size_t>(a)].d_at(k);
            return da + f * (t[static_cast<std::size_t>(b)].d_at(k) - da);
        }
        return (a >= 0 ? t[static_cast<std::size_t>(a)].d_at(k) : 0.0) + off;
    }
};

struct Layout {
    std::vector<SlotDef> slots;  // left to right along the chain
    int centre = -1;             // two-way: the slot between the directions
};

bool is_yellow(BoundaryType t) {
    return t == BoundaryType::kYellowSolid || t == BoundaryType::kYellowBroken || t == BoundaryType::kDoubleYellow;
}
bool is_broken(BoundaryType t) { return t == BoundaryType::kWhiteBroken || t == BoundaryType::kYellowBroken; }
// A line nothing lies beyond: the road's edge as far as the paint says.
bool is_edge(BoundaryType t) {
    return t == BoundaryType::kWhiteSolid || t == BoundaryType::kCurb || t == BoundaryType::kYellowSolid ||
           t == BoundaryType::kDoubleYellow;
}
int lanes_in(double width_m, double lane_w) { return std::max(1, static_cast<int>(std::lround(width_m / lane_w))); }

// Expected lanes from the tags (tagged) or from the width, left and right of the centre along the chain.
struct Expect {
    bool oneway = false, tagged = false;
    int total = 1, left = 0, right = 0;  // two-way: left + right == total
    int island = 0;                      // a ring's island: +1 left of the chain, -1 right, 0 not a ring
};
Expect expect(const Attrs& a, double lane_w, const LaneletConfig& cfg) {
    Expect e;
    e.oneway = a.travel != Travel::kBoth;
    std::optional<int> total = a.lanes;
    if (!total && (a.lanes_along || a.lanes_against)) total = a.lanes_along.value_or(0) + a.lanes_against.value_or(0);
    e.tagged = total.has_value() && *total > 0;
    if (a.roundabout && e.oneway)  // traffic circles the island anticlockwise in right-hand traffic
        e.island = (a.travel == Travel::kAlong ? 1 : -1) * (cfg.left_hand_traffic ? -1 : 1);
    if (e.oneway) {
        e.total = e.tagged ? *total : lanes_in(a.width_m, lane_w);
        return e;
    }
    int along = 0, against = 0;
    if (a.lanes_along && a.lanes_against && *a.lanes_along + *a.lanes_against > 0) {
        along = *a.lanes_along, against = *a.lanes_against;
    } else if (e.tagged && *total >= 2) {
        against = *total / 2, along = *total - against;
    } else {
        along = against = lanes_in(0.5 * a.width_m, lane_w);
    }
    along = std::max(1, along), against = std::max(1, against);
    // Right-hand traffic: the lanes along the chain lie right of the centre.
    e.right = cfg.left_hand_traffic ? against : along;
    e.left = cfg.left_hand_traffic ? along : against;
    e.total = e.left + e.right;
    return e;
}

Layout osm_layout(const Expect& e, const Attrs& a, const LaneletConfig& cfg) {
    Layout l;
    const int n = e.total;
    const double lw = std::clamp(a.width_m / n, cfg.min_lane_width_m, cfg.max_lane_width_m);
    for (int j = 0; j <= n; ++j) {
        SlotDef s;
        s.off = (0.5 * n - j) * lw;
        s.type = j == 0 || j == n ? BoundaryType::kCurb : BoundaryType::kNone;
        l.slots.push_back(s);
    }
    if (!e.oneway) l.centre = e.left;
    return l;
}

// Extra lanes beyond the outermost line of one side: at least one beyond a broken line (lanes lie on both sides
// of it); beyond any line as many as the tags ask for over what the paint shows (a kerb or bus lane beyond a
// solid line is common, and OSM counts it).
int extension(BoundaryType outer, int paint_lanes, int expected, bool tagged) {
    if (paint_lanes == 0) return std::max(1, expected);
    const int missing = tagged ? std::max(0, expected - paint_lanes) : 0;
    return is_broken(outer) ? std::max(1, missing) : missing;
}

class LayoutMaker {
public:
    LayoutMaker(const std::vector<Track>& tracks, const LaneletConfig& cfg, double lane_w)
        : t_(tracks), cfg_(cfg), lw_(lane_w) {}

    Layout make(std::vector<int> active, int k_mid, const Attrs& a) const {
        const Expect e = expect(a, lw_, cfg_);
        if (active.empty()) return osm_layout(e, a, cfg_);
        std::vector<double> dm;
        for (int t : active) dm.push_back(t_[static_cast<std::size_t>(t)].d_at(k_mid));
        std::vector<int> gap_lanes;
        for (std::size_t i = 0; i + 1 < active.size(); ++i) gap_lanes.push_back(lanes_in(dm[i] - dm[i + 1], lw_));
        if (e.island != 0 && e.tagged) drop_ring_flares(e, active, dm, gap_lanes);
        int centre_track = -1;  // index into active
        if (!e.oneway) {
            double best = 1e300;
            for (std::size_t i = 0; i < active.size(); ++i)
                if (is_yellow(type(active[i])) && std::abs(dm[i]) < best)
                    best = std::abs(dm[i]), centre_track = static_cast<int>(i);
            if (centre_track < 0 && active.size() == 1 && std::abs(dm[0]) < lw_) centre_track = 0;
        }
        if (active.size() == 1 && centre_track < 0) return single_line(active[0], dm[0], e);
        int e_left = 0, e_right = 0;
        if (centre_track >= 0) {
            const auto c = static_cast<std::size_t>(centre_track);
            const int p_left =
                std::accumulate(gap_lanes.begin(), gap_lanes.begin() + static_cast<std::ptrdiff_t>(c), 0);
            const int p_right = std::accumulate(gap_lanes.begin() + static_cast<std::ptrdiff_t>(c), gap_lanes.end(), 0);
            e_left = extension(type(active.front()), p_left, e.left, e.tagged);
            e_right = extension(type(active.back()), p_right, e.right, e.tagged);
        } else {
            const int paint = std::accumulate(gap_lanes.begin(), gap_lanes.end(), 0);
            e_left = extension(type(active.front()), paint, 0, false);
            e_right = extension(type(active.back()), paint, 0, false);
            fit_total(e, active, gap_lanes, dm, a.width_m, e_left, e_right);
        }
        Layout l = slots_of(active, gap_lanes, e_left, e_right);
        if (!e.oneway)
            l.centre = centre_track >= 0 ? e_left + first_slot_of(gap_lanes, centre_track) : split(l, e, k_mid);
        return l;
    }

private:
    BoundaryType type(int t) const { return t_[static_cast<std::size_t>(t)].type; }

    // A ring's lanes are counted from its island: where the paint shows more lanes than tagged, the lines beyond
    // them on the outer side are the flares of entries and exits, which the junction lanelets model. The lines
    // run left to right; the outer side is the right where the island lies left (island > 0).
    static void drop_ring_flares(const Expect& e, std::vector<int>& active, std::vector<double>& dm,
                                 std::vector<int>& gap_lanes) {
        while (!gap_lanes.empty() && std::accumulate(gap_lanes.begin(), gap_lanes.end(), 0) > e.total) {
            if (e.island > 0) {
                active.pop_back(), dm.pop_back(), gap_lanes.pop_back();
            } else {
                active.erase(active.begin()), dm.erase(dm.begin()), gap_lanes.erase(gap_lanes.begin());
            }
        }
    }

    // The tagged lane count wins over the paint: missing lanes are added beyond the outer lines, and virtual
    // dividers dropped where the paint shows more lanes than tagged.
    void fit_total(const Expect& e, const std::vector<int>& active, std::vector<int>& gap_lanes,
                   const std::vector<double>& dm, double width_m, int& e_left, int& e_right) const {
        if (!e.tagged) return;
        auto total = [&] { return std::accumulate(gap_lanes.begin(), gap_lanes.end(), 0) + e_left + e_right; };
        // Missing lanes go beyond a line that is not an edge first, else to the side with more room inside the
        // OSM width, else to the kerb side of the traffic.
        const bool left_open = !is_edge(type(active.front())), right_open = !is_edge(type(active.back()));
        const double room_left = 0.5 * width_m - dm.front(), room_right = 0.5 * width_m + dm.back();
        const bool kerb_left = cfg_.left_hand_traffic;
        while (total() < e.total) {
            bool left = left_open != right_open                        ? left_open
                        : std::abs(room_left - room_right) > 0.5 * lw_ ? room_left > room_right
                                                                       : kerb_left;
            if (left_open == right_open && e_left + e_right > 0)
                left = e_left < e_right ? true : e_right < e_left ? false : left;
            (left ? e_left : e_right) += 1;
        }
        for (std::size_t i = 0; i < gap_lanes.size() && total() > e.total; ++i)
            while (gap_lanes[i] > 1 && total() > e.total &&
                   (dm[i] - dm[i + 1]) / (gap_lanes[i] - 1) <= cfg_.max_lane_width_m)
                --gap_lanes[i];
    }

    Layout single_line(int track, double d0, const Expect& e) const {
        Layout l;
        const BoundaryType ty = type(track);
        const bool divider = is_broken(ty) || (e.oneway && std::abs(d0) < 0.5 * lw_ && e.total >= 2);
        int n_left = 0, n_right = 0;
        if (divider && !e.oneway) {
            n_left = e.left, n_right = e.right;
        } else if (divider) {
            n_left = std::max(1, e.total / 2), n_right = std::max(1, e.total - n_left);
        } else {
            // An edge line: the lanes lie on its inner side (towards the OSM line). On a ring, the island's edge
            // unless it lies over a lane beyond the OSM line away from the island: the island's edge runs all
            // round, while the outer edge breaks at every entry and exit (and the ring's OSM line is often
            // drawn near the island).
            const bool island_edge = e.island != 0 && e.island * d0 > -lw_;
            const bool lanes_right = island_edge ? e.island > 0 : d0 > 0;
            (lanes_right ? n_right : n_left) = std::max(e.oneway ? 1 : 2, e.total);
        }
        l = slots_of({track}, {}, n_left, n_right);
        if (!e.oneway) l.centre = divider ? n_left : e.left;  // an edge line: the first e.left lanes run against
        return l;
    }

    // The slot index of active[idx] before any extension slots: tracks and the dividers between them.
    static int first_slot_of(const std::vector<int>& gap_lanes, int idx) {
        return std::accumulate(gap_lanes.begin(), gap_lanes.begin() + idx, 0);
    }

    Layout slots_of(const std::vector<int>& active, const std::vector<int>& gap_lanes, int e_left, int e_right) const {
        Layout l;
        for (int j = e_left; j >= 1; --j) {
            SlotDef s;
            s.a = active.front(), s.off = j * lw_;
            s.type = j == e_left ? BoundaryType::kCurb : BoundaryType::kNone;
            l.slots.push_back(s);
        }
        for (std::size_t i = 0; i < active.size(); ++i) {
            SlotDef s;
            s.track = active[i], s.type = type(active[i]);
            l.slots.push_back(s);
            if (i + 1 == active.size()) break;
            const int c = gap_lanes[i];
            for (int j = 1; j < c; ++j) {
                SlotDef v;
                v.a = active[i], v.b = active[i + 1], v.f = static_cast<double>(j) / c;
                l.slots.push_back(v);
            }
        }
        for (int j = 1; j <= e_right; ++j) {
            SlotDef s;
            s.a = active.back(), s.off = -j * lw_;
            s.type = j == e_right ? BoundaryType::kCurb : BoundaryType::kNone;
            l.slots.push_back(s);
        }
        return l;
    }

    // The centre of a two-way road without a yellow line: by the tagged counts when they add up, else the inner
    // slot nearest the OSM centre line, solid lines preferred (German roads part the directions by a solid or a
    // broken white line; a broken line between same-direction lanes is the commoner one).
    int split(const Layout& l, const Expect& e, int k_mid) const {
        const int lanes = static_cast<int>(l.slots.size()) - 1;
        if (lanes < 2) return -1;
        if (e.tagged && lanes == e.total) return e.left;
        int best = 1;
        double best_cost = 1e300;
        for (int s = 1; s < lanes; ++s) {
            const SlotDef& sd = l.slots[static_cast<std::size_t>(s)];
            const double pen = sd.track < 0 ? 0.25 * lw_ : is_broken(sd.type) ? 0.5 * lw_ : 0.0;
            const double cost = std::abs(sd.d_at(t_, k_mid)) + pen;
            if (cost < best_cost) best_cost = cost, best = s;
        }
        return best;
    }

    const std::vector<Track>& t_;
    const LaneletConfig& cfg_;
    double lw_;
};

// Tracks alive at station k, left to right, less those closer than a minimum lane width to a longer one: two
// lines that close are one boundary (a copy, or a line beside a lane that is only opening).
std::vector<int> active_at(const std::vector<Track>& t, int k, double min_w) {
    std::vector<std::pair<double, int>> a;
    for (std::size_t i = 0; i < t.size(); ++i)
        if (t[i].k0() <= k && k <= t[i].k1()) a.push_back({t[i].d_at(k), static_cast<int>(i)});
    std::sort(a.begin(), a.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (std::size_t j = 0; j + 1 < a.size();) {
        if (a[j].first - a[j + 1].first >= min_w) {
            ++j;
            continue;
        }
        const bool drop_first =
            t[static_cast<std::size_t>(a[j].second)].support_m < t[static_cast<std::size_t>(a[j + 1].second)].support_m;
        a.erase(a.begin() + static_cast<std::ptrdiff_t>(drop_first ? j : j + 1));
        if (j > 0) --j;
    }
    std::vector<int> out;
    for (const auto& [d, i] : a) out.push_back(i);
    return out;
}

// A lane that opens (or closes) beside another: its line is closer than a lane width to the neighbour where the
// lane begins, so active_at drops it there. While the gap keeps narrowing towards the lane's end and is at least
// half a lane width, the line stays: the lane starts where it is half open, as maps draw it. A parallel copy of
// a line never narrows and so never comes back.
void extend_openings(std::vector<std::vector<int>>& active, const std::vector<Track>& t, int kA,
                     const LaneletConfig& cfg) {
    const int n = static_cast<int>(active.size());
    auto has = [&](int i, int tr) {
        return std::find(active[static_cast<std::size_t>(i)].begin(), active[static_cast<std::size_t>(i)].end(), tr) !=
               active[static_cast<std::size_t>(i)].end();
    };
    // The smallest gap from track tr to the lines active at station index i.
    auto gap = [&](int i, int tr) {
        double g = 1e300;
        const double d = t[static_cast<std::size_t>(tr)].d_at(kA + i);
        for (int o : active[static_cast<std::size_t>(i)])
            if (o != tr) g = std::min(g, std::abs(t[static_cast<std::size_t>(o)].d_at(kA + i) - d));
        return g;
    };
    auto extend = [&](int tr, int i, int dir) {  // from station index i, where tr is active, outwards
        double last_gap = gap(i, tr);
        for (int j = i + dir; j >= 0 && j < n && !has(j, tr); j += dir) {
            const int k = kA + j;
            if (k < t[static_cast<std::size_t>(tr)].k0() || k > t[static_cast<std::size_t>(tr)].k1()) break;
            const double g = gap(j, tr);
            if (g < 0.5 * cfg.min_lane_width_m || g > last_gap - 0.01 * cfg.station_step_m) break;
            auto& a = active[static_cast<std::size_t>(j)];
            a.push_back(tr);
            std::sort(a.begin(), a.end(), [&](int x, int y) {
                return t[static_cast<std::size_t>(x)].d_at(k) > t[static_cast<std::size_t>(y)].d_at(k);
            });
            last_gap = g;
        }
    };
    for (int tr = 0; tr < static_cast<int>(t.size()); ++tr) {
        // Every start and end of the track's active stretches (a line can be dropped in the middle too: where a
        // lane closes and another opens beside it).
        std::vector<std::pair<int, int>> ends;
        for (int j = 0; j < n; ++j) {
            if (!has(j, tr)) continue;
            if (j > 0 && !has(j - 1, tr)) ends.push_back({j, -1});
            if (j + 1 < n && !has(j + 1, tr)) ends.push_back({j, 1});
        }
        for (const auto& [j, dir] : ends) extend(tr, j, dir);
    }
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
}

// The chain's lane width: the median gap between neighbouring lines that look like one lane, else the width
// over the tagged lane count, else the default.
double lane_width(const Chain& ch, const std::vector<std::vector<int>>& active, const std::vector<Track>& t, int kA,
                  const LaneletConfig& cfg) {
    std::vector<double> gaps;
    for (std::size_t i = 0; i < active.size(); ++i) {
        const int k = kA + static_cast<int>(i);
        for (std::size_t j = 0; j + 1 < active[i].size(); ++j) {
            const double g = t[static_cast<std::size_t>(active[i][j])].d_at(k) -
                             t[static_cast<std::size_t>(active[i][j + 1])].d_at(k);
            if (g >= cfg.min_lane_width_m && g <= cfg.max_lane_width_m) gaps.push_back(g);
        }
    }
    if (!gaps.empty()) return median(std::move(gaps));
    const Attrs& a = ch.attrs_at(ch.stations() / 2);
    const int n = a.lanes.value_or(a.lanes_along.value_or(0) + a.lanes_against.value_or(0));
    if (n > 0) return std::clamp(a.width_m / n, cfg.min_lane_width_m, cfg.max_lane_width_m);
    return cfg.default_lane_width_m;
}

struct Run {
    int k0 = 0, k1 = 0;  // own stations, inclusive
    int group = 0;
    std::vector<int> active;
    int size() const { return k1 - k0 + 1; }
};

// Stretches of one cross-section; those shorter than min_n stations join their longer neighbour of the same
// tag group (a line that stops a few metres early, a fragment's flicker).
std::vector<Run> runs_of(const std::vector<std::vector<int>>& active, const std::vector<int>& group, int kA,
                         int min_n) {
    std::vector<Run> runs;
    for (std::size_t i = 0; i < active.size(); ++i) {
        const int k = kA + static_cast<int>(i);
        if (!runs.empty() && runs.back().group == group[i] && runs.back().active == active[i])
            runs.back().k1 = k;
        else
            runs.push_back({k, k, group[i], active[i]});
    }
    while (true) {
        int worst = -1;
        for (std::size_t r = 0; r < runs.size(); ++r) {
            const bool has_nb = (r > 0 && runs[r - 1].group == runs[r].group) ||
                                (r + 1 < runs.size() && runs[r + 1].group == runs[r].group);
            if (runs[r].size() < min_n && has_nb &&
                (worst < 0 || runs[r].size() < runs[static_cast<std::size_t>(worst)].size()))
                worst = static_cast<int>(r);
        }
        if (worst < 0) break;
        const auto w = static_cast<std::size_t>(worst);
        const bool left_ok = w > 0 && runs[w - 1].group == runs[w].group;
        const bool right_ok = w + 1 < runs.size() && runs[w + 1].group == runs[w].group;
        const bool into_left = left_ok && (!right_ok || runs[w - 1].size() >= runs[w + 1].size());
        if (into_left)
            runs[w - 1].k1 = runs[w].k1;
        else
            runs[w + 1].k0 = runs[w].k0;
        runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(w));
        for (std::size_t r = 0; r + 1 < runs.size();) {  // neighbours that became equal are one run
            if (runs[r].group == runs[r + 1].group && runs[r].active == runs[r + 1].active) {
                runs[r].k1 = runs[r + 1].k1;
                runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(r) + 1);
            } else {
                ++r;
            }
        }
    }
    return runs;
}

BoundaryType majority_type(const Track& t, int k0, int k1) {
    std::array<int, 8> n{};
    for (std::size_t i = 0; i < t.k.size(); ++i)
        if (t.k[i] >= k0 && t.k[i] <= k1) ++n[static_cast<std::size_t>(t.types[i])];
    const auto best = std::max_element(n.begin(), n.end());
    return *best > 0 ? static_cast<BoundaryType>(best - n.begin()) : t.type;
}

Piece make_piece(const Chain& ch, const std::vector<Track>& tracks, const Layout& l, int k0, int k1,
                 const LaneletConfig& cfg) {
    Piece p;
    p.k0 = k0, p.k1 = k1;
    const Attrs& a = ch.attrs_at((k0 + k1) / 2);
    p.road_id = a.road_id;
    for (const SlotDef& sd : l.slots) {
        Slot s;
        s.track = sd.track;
        s.type = sd.track >= 0 ? majority_type(tracks[static_cast<std::size_t>(sd.track)], k0, k1) : sd.type;
        for (int k = k0; k <= k1; ++k) s.pts.push_back(ch.at(k, sd.d_at(tracks, k)));
        p.slots.push_back(std::move(s));
    }
    const int lanes = static_cast<int>(p.slots.size()) - 1;
    const int side_left = cfg.left_hand_traffic ? 1 : -1;  // the direction of the lanes left of the centre
    for (int i = 0; i < lanes; ++i) {
        PieceLane pl;
        pl.a = i, pl.b = i + 1;
        if (a.travel == Travel::kAlong)
            pl.dir = 1;
        else if (a.travel == Travel::kAgainst)
            pl.dir = -1;
        else if (l.centre > 0 && l.centre < static_cast<int>(p.slots.size()) - 1)
            pl.dir = i < l.centre ? side_left : -side_left;
        else
            pl.dir = 1;  // a two-way road with room for one lane only: it runs along
        p.lanes.push_back(pl);
    }
    return p;
}

// The stations the chain's lanes cover. Lanes run where most of the cross-section is painted (an edge line that
// runs on past a T junction does not take the lanes into the junction), at least to max_unpainted_end_m short of
// where the junction's widest road ends, and never into a junction: paint that runs on through it (a ring road's
// inner lines, lines drawn across a junction) is the junction lanelets' business.
std::pair<int, int> extent(const Chain& ch, const std::vector<Track>& tracks, const Network& net,
                           const LaneletConfig& cfg) {
    const int last = ch.stations() - 1;
    const double step = cfg.station_step_m;
    const int trim0 = static_cast<int>(std::ceil(junction_trim_m(net, ch.v_start, cfg) / step));
    const int trim1 = static_cast<int>(std::ceil(junction_trim_m(net, ch.v_end, cfg) / step));
    int kA = trim0, kB = last - trim1;
    if (!tracks.empty()) {
        std::vector<int> count(static_cast<std::size_t>(last) + 1, 0);
        for (int k = 0; k <= last; ++k)
            count[static_cast<std::size_t>(k)] = static_cast<int>(active_at(tracks, k, cfg.min_lane_width_m).size());
        const int most = *std::max_element(count.begin(), count.end());
        int first_full = last, last_full = 0;
        for (int k = 0; k <= last; ++k)
            if (2 * count[static_cast<std::size_t>(k)] > most)
                first_full = std::min(first_full, k), last_full = std::max(last_full, k);
        const int slack = static_cast<int>(std::lround(cfg.max_unpainted_end_m / step));
        kA = std::min(first_full, trim0 + slack);
        kB = std::max(last_full, last - trim1 - slack);
    }
    kA = std::clamp(std::max(kA, trim0), 0, last), kB = std::clamp(std::min(kB, last - trim1), 0, last);
    if (kB - kA < 2) {  // a road shorter than its junctions: keep a short middle piece
        const int mid = (kA + kB) / 2;
        kA = std::max(0, mid - 1), kB = std::min(last, kA + 2);
    }
    return {kA, kB};
}

// The active tracks of stations kA..kB and their tag groups (a new group where the tags change the layout).
// Stations before the first and after the last line seen take the nearest seen cross-section.
std::vector<std::vector<int>> cross_sections(const Chain& ch, const std::vector<Track>& tracks, int kA, int kB,
                                             const LaneletConfig& cfg, std::vector<int>& group) {
    std::vector<std::vector<int>> active;
    int g = 0;
    for (std::size_t pi = 0; pi < ch.parts.size(); ++pi) {
        if (pi > 0 && !ch.parts[pi].attrs.same_layout(ch.parts[pi - 1].attrs)) ++g;
        for (int k = std::max(kA, pi == 0 ? 0 : ch.parts[pi].k0 + 1); k <= std::min(kB, ch.parts[pi].k1); ++k) {
            active.push_back(active_at(tracks, k, cfg.min_lane_width_m));
            group.push_back(g);
        }
    }
    extend_openings(active, tracks, kA, cfg);
    const auto first = std::find_if(active.begin(), active.end(), [](const auto& a) { return !a.empty(); });
    if (first != active.end()) {
        for (auto it = active.begin(); it != first; ++it) *it = *first;
        const auto lastp = std::find_if(active.rbegin(), active.rend(), [](const auto& a) { return !a.empty(); });
        for (auto it = active.rbegin(); it != lastp; ++it) *it = *lastp;
    }
    return active;
}

}  // namespace

std::vector<Piece> build_pieces(const Chain& ch, const std::vector<Track>& tracks, const Network& net,
                                const LaneletConfig& cfg, std::vector<PieceLink>* links) {
    if (ch.stations() < 2) return {};
    const auto [kA, kB] = extent(ch, tracks, net, cfg);
    std::vector<int> group;
    std::vector<std::vector<int>> active = cross_sections(ch, tracks, kA, kB, cfg, group);
    const double lane_w = lane_width(ch, active, tracks, kA, cfg);
    const int min_n = std::max(2, static_cast<int>(std::lround(cfg.min_piece_m / cfg.station_step_m)));
    const std::vector<Run> runs = runs_of(active, group, kA, min_n);
    const LayoutMaker maker(tracks, cfg, lane_w);
    std::vector<Piece> pieces;
    for (std::size_t r = 0; r < runs.size(); ++r) {
        const int k0 = runs[r].k0, k1 = r + 1 < runs.size() ? runs[r + 1].k0 : runs[r].k1;
        if (k1 <= k0) continue;
        const Layout l = maker.make(runs[r].active, (k0 + k1) / 2, ch.attrs_at((k0 + k1) / 2));
        pieces.push_back(make_piece(ch, tracks, l, k0, k1, cfg));
    }
    for (std::size_t i = 0; i + 1 < pieces.size(); ++i)
        if (pieces[i].k1 == pieces[i + 1].k0)
            snap_cut(pieces[i], pieces[i + 1], static_cast<int>(i), static_cast<int>(i) + 1, cfg, links);
    return pieces;
}

}  // namespace host::lanelet::detail
