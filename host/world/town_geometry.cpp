// Procedural towns, part 2: lanes and typed boundaries of every street, junction lanes, the roundabout and
// turning circles, and the OSM-style roads.
#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>

#include "host/world/town_detail.h"

namespace host::world::detail {
namespace {

using hdmap::BoundaryType;
using Offset = std::function<double(double)>;

constexpr double kStep_m = 1.0;

Polyline offset_range(const Polyline& c, const std::vector<double>& s, const Offset& off, double lo, double hi) {
    const Polyline sub = sub_line(c, s, lo, hi);
    const std::vector<double> ss = arc_lengths(sub);
    std::vector<double> o(sub.size());
    for (std::size_t i = 0; i < sub.size(); ++i) o[i] = off(lo + ss[i]);
    return offset_line(sub, o);
}

Eigen::Vector2d end_dir(const Polyline& p, bool at_end) {  // direction of travel at the start or the end
    return at_end ? Eigen::Vector2d((p.back() - p[p.size() - 2]).normalized())
                  : Eigen::Vector2d((p[1] - p[0]).normalized());
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// One end of a street at a junction.
struct Arm {
    Eigen::Vector2d point, out_dir;  // the trimmed end on the centre line; pointing away from the junction
    double half_width_m = 3.5;
    std::vector<int> in_lanes, out_lanes;  // map lanes arriving / leaving, leftmost (in travel) first
    int junction = -1;                     // the OSM junction where the arm meets a roundabout
};

class Builder {
public:
    Builder(Town& town, Rng& rng) : t_(town), rng_(rng) {}

    int boundary(Polyline pts, BoundaryType type, const std::string& road) {
        hdmap::Boundary b;
        b.source_id = "b" + std::to_string(t_.map.boundaries.size());
        b.road_id = road;
        b.type = type;
        b.points_local = std::move(pts);
        t_.map.boundaries.push_back(std::move(b));
        return static_cast<int>(t_.map.boundaries.size()) - 1;
    }
    int lane(Polyline centre, std::vector<int> left, std::vector<int> right, const std::string& road, bool junction,
             const char* kind = "driving") {
        hdmap::Lane l;
        l.source_id = "l" + std::to_string(t_.map.lanes.size());
        l.road_id = road;
        l.kind = kind;
        l.left = std::move(left);
        l.right = std::move(right);
        l.is_intersection = junction;
        l.centerline_local = std::move(centre);
        t_.map.lanes.push_back(std::move(l));
        return static_cast<int>(t_.map.lanes.size()) - 1;
    }
    void link(int from, int to) { t_.map.lanes[static_cast<std::size_t>(from)].successors.push_back(to); }
    const Polyline& centre(int lane) const { return t_.map.lanes[static_cast<std::size_t>(lane)].centerline_local; }

    // A junction lane from the end of lane a to the start of lane b, with virtual (unpainted) sides.
    int connector(int a, int b, double width_m, const std::string& road) {
        const Polyline& pa = centre(a);
        const Polyline& pb = centre(b);
        Polyline c = hermite(pa.back(), end_dir(pa, true), pb.front(), end_dir(pb, false), kStep_m);
        return connect_along(a, b, std::move(c), width_m, road);
    }
    int connect_along(int a, int b, Polyline c, double width_m, const std::string& road) {
        const int l = boundary(offset_line(c, 0.5 * width_m), BoundaryType::kNone, road);
        const int r = boundary(offset_line(c, -0.5 * width_m), BoundaryType::kNone, road);
        const int id = lane(std::move(c), {l}, {r}, road, true);
        if (a >= 0) link(a, id);
        if (b >= 0) link(id, b);
        return id;
    }

    Town& t_;
    Rng& rng_;
};

// The lanes and boundaries of one street between its trimmed ends; fills the arms at both ends.
void build_street(Builder& B, const GraphEdge& e, const Polyline& c, const std::string& road, Arm& at_a, Arm& at_b) {
    const std::vector<double> s = arc_lengths(c);
    const double L = s.back(), w = e.lane_width_m;
    auto constant = [](double v) { return Offset([v](double) { return v; }); };
    auto mid = [](const Offset& f, const Offset& g) {
        return Offset([f, g](double x) { return 0.5 * (f(x) + g(x)); });
    };
    std::vector<int> fwd, bwd;  // leftmost first
    if (e.oneway) {
        const int n = e.lanes_forward;
        std::vector<int> lines;
        for (int k = 0; k <= n; ++k)
            lines.push_back(B.boundary(offset_range(c, s, constant(0.5 * n * w - k * w), 0, L),
                                       k == 0 || k == n ? e.edge_line : BoundaryType::kWhiteBroken, road));
        for (int k = 0; k < n; ++k)
            fwd.push_back(B.lane(offset_range(c, s, constant(0.5 * n * w - (k + 0.5) * w), 0, L),
                                 {lines[static_cast<std::size_t>(k)]}, {lines[static_cast<std::size_t>(k) + 1]}, road,
                                 false));
        at_a.half_width_m = at_b.half_width_m = 0.5 * n * w;
    } else {
        const int centre = B.boundary(offset_range(c, s, constant(0), 0, L), e.centre_line, road);
        // The taper: an extra outer lane on the forward side, opening over 25 m from 30 % and closing at 70 %.
        const bool taper = e.taper && L > 110;
        const double t0 = 0.3 * L, t1 = t0 + 25, t3 = 0.7 * L, t2 = t3 - 25;
        const Offset extra = [=](double x) {
            if (!taper || x <= t0 || x >= t3) return 0.0;
            return w * (x < t1 ? (x - t0) / (t1 - t0) : (x > t2 ? (t3 - x) / (t3 - t2) : 1.0));
        };
        const double pa = 0.5 * (t0 + t1), pb = 0.5 * (t2 + t3);  // where the new lane is half open
        for (int side = 0; side < 2; ++side) {
            const double sign = side == 0 ? -1.0 : 1.0;  // forward lanes on the right of the centre line
            const int n = side == 0 ? e.lanes_forward : e.lanes_backward;
            std::vector<Offset> off{constant(0)};
            std::vector<int> lines{centre};
            for (int k = 1; k <= n; ++k) {
                off.push_back(constant(sign * k * w));
                if (k < n)
                    lines.push_back(B.boundary(offset_range(c, s, off.back(), 0, L), BoundaryType::kWhiteBroken, road));
            }
            std::vector<int>& lanes = side == 0 ? fwd : bwd;
            const bool with_taper = taper && side == 0;
            const bool cycle = e.cycle_track_side == static_cast<int>(sign);  // never with the taper (make_layout)
            const Offset outer = with_taper ? Offset([=](double x) { return sign * (n * w + extra(x)); }) : off.back();
            std::vector<int> outer_pieces;
            if (with_taper) {
                for (auto [lo, hi] : {std::pair{0.0, pa}, std::pair{pa, pb}, std::pair{pb, L}})
                    outer_pieces.push_back(B.boundary(offset_range(c, s, outer, lo, hi), e.edge_line, road));
            } else {
                // Beside a cycle track the outer edge is always painted: it parts the car lanes from the bikes'.
                outer_pieces.push_back(
                    B.boundary(offset_range(c, s, outer, 0, L), cycle ? BoundaryType::kWhiteSolid : e.edge_line, road));
            }
            for (int k = 0; k < n; ++k) {
                const bool last = k == n - 1;
                std::vector<int> right;
                if (!last)
                    right = {lines[static_cast<std::size_t>(k) + 1]};
                else if (!with_taper)
                    right = outer_pieces;
                else {
                    const int inner =
                        B.boundary(offset_range(c, s, off.back(), pa, pb), BoundaryType::kWhiteBroken, road);
                    right = {outer_pieces[0], inner, outer_pieces[2]};
                    Polyline ec = offset_range(c, s, mid(off.back(), outer), pa, pb);
                    B.lane(std::move(ec), {inner}, {outer_pieces[1]}, road, false);  // the added lane
                }
                Polyline lc = offset_range(
                    c, s, mid(off[static_cast<std::size_t>(k)], off[static_cast<std::size_t>(k) + 1]), 0, L);
                if (side == 1) lc = reversed(std::move(lc));
                lanes.push_back(B.lane(std::move(lc), {lines[static_cast<std::size_t>(k)]}, right, road, false));
            }
            if (cycle) {
                // The two-way cycle track: the inner bike lane runs with this side's traffic, the outer against it.
                const double o = n * w, bw = e.cycle_lane_width_m;
                const int yellow =
                    B.boundary(offset_range(c, s, constant(sign * (o + bw)), 0, L), BoundaryType::kYellowBroken, road);
                const int edge = B.boundary(offset_range(c, s, constant(sign * (o + 2 * bw)), 0, L),
                                            BoundaryType::kWhiteSolid, road);
                Polyline with = offset_range(c, s, constant(sign * (o + 0.5 * bw)), 0, L);
                Polyline against = offset_range(c, s, constant(sign * (o + 1.5 * bw)), 0, L);
                if (side == 1)
                    with = reversed(std::move(with));  // backward traffic runs against the centre line
                else
                    against = reversed(std::move(against));
                B.lane(std::move(with), outer_pieces, {yellow}, road, false, "biking");
                B.lane(std::move(against), {yellow}, {edge}, road, false, "biking");
            }
        }
        at_a.half_width_m = at_b.half_width_m = e.two_way_half_width_m();
    }
    at_a.point = c.front();
    at_a.out_dir = end_dir(c, false);
    at_b.point = c.back();
    at_b.out_dir = -end_dir(c, true);
    // Forward lanes leave a and arrive at b; backward lanes the opposite way.
    at_a.out_lanes = fwd;
    at_b.in_lanes = fwd;
    at_a.in_lanes = bwd;
    at_b.out_lanes = bwd;
}

// Junction lanes between every pair of arms: straight lane by lane, left turns from the leftmost lane, right
// turns from the rightmost; no U-turns.
void connect_junction(Builder& B, const std::vector<Arm>& arms, const std::string& road) {
    for (std::size_t a = 0; a < arms.size(); ++a)
        for (std::size_t b = 0; b < arms.size(); ++b) {
            if (a == b || arms[a].in_lanes.empty() || arms[b].out_lanes.empty()) continue;
            const Eigen::Vector2d din = -arms[a].out_dir, dout = arms[b].out_dir;
            const double turn = std::atan2(cross(din, dout), din.dot(dout));
            const auto& in = arms[a].in_lanes;
            const auto& out = arms[b].out_lanes;
            if (std::abs(turn) > 2.6) continue;
            if (std::abs(turn) < 0.6) {
                for (std::size_t k = 0; k < in.size(); ++k)
                    B.connector(in[k], out[std::min(k, out.size() - 1)], 3.2, road);
            } else if (turn > 0) {
                B.connector(in.front(), out.front(), 3.2, road);
            } else {
                B.connector(in.back(), out.back(), 3.2, road);
            }
        }
}

Polygon hull(const std::vector<Eigen::Vector2d>& pts) {
    std::vector<cv::Point2f> p, h;
    for (const auto& q : pts) p.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
    cv::convexHull(p, h);
    Polygon out;
    for (const auto& q : h) out.emplace_back(q.x, q.y);
    return out;
}

Polygon junction_pad(const std::vector<Arm>& arms) {
    std::vector<Eigen::Vector2d> pts;
    for (const Arm& a : arms) {
        const Eigen::Vector2d n(-a.out_dir.y(), a.out_dir.x());
        pts.push_back(a.point + (a.half_width_m + 0.3) * n);
        pts.push_back(a.point - (a.half_width_m + 0.3) * n);
    }
    return hull(pts);
}

Polyline arc(const Eigen::Vector2d& c, double r, double a0, double a1) {  // counter-clockwise from a0 to a1
    while (a1 <= a0) a1 += 2 * M_PI;
    const int n = std::max(2, static_cast<int>(std::ceil(r * (a1 - a0) / kStep_m)));
    Polyline out;
    for (int k = 0; k <= n; ++k) {
        const double a = a0 + (a1 - a0) * k / n;
        out.push_back(c + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return out;
}

// A one- or two-lane roundabout (counter-clockwise: right-hand traffic) joining the arms. The ring is cut at
// every arm's exit and entry, so that junction lanes meet ring lanes end to end: pieces in front of an arm have
// an open (unpainted) outer edge, pieces between arms a solid one.
void build_roundabout(Builder& B, const Eigen::Vector2d& c, double R, int lanes, std::vector<Arm> arms,
                      const std::string& road) {
    const double w = 4.0;
    auto angle = [&](const Eigen::Vector2d& p) { return std::atan2(p.y() - c.y(), p.x() - c.x()); };
    std::sort(arms.begin(), arms.end(), [&](const Arm& a, const Arm& b) { return angle(a.point) < angle(b.point); });
    const std::size_t n = arms.size();
    const double r_in = R - 0.5 * lanes * w, r_out = R + 0.5 * lanes * w;
    std::vector<double> ang(n), gap(n);
    for (std::size_t i = 0; i < n; ++i) {
        ang[i] = angle(arms[i].point);
        gap[i] = (arms[i].half_width_m + 5.0) / r_out;
    }
    // Pieces in ring order: B_i (exit of arm i .. entry of arm i), A_i (entry of arm i .. exit of arm i + 1).
    std::vector<int> outer_lane, inner_lane;
    std::vector<double> cut;
    for (std::size_t i = 0; i < n; ++i) {
        cut.push_back(ang[i] - gap[i]);
        cut.push_back(ang[i] + gap[i]);
    }
    for (std::size_t k = 0; k < cut.size(); ++k) {
        const double a0 = cut[k], a1 = cut[(k + 1) % cut.size()];
        const bool in_front_of_arm = k % 2 == 0;
        const int inner = B.boundary(arc(c, r_in, a0, a1), BoundaryType::kWhiteSolid, road);
        const int outer =
            B.boundary(arc(c, r_out, a0, a1), in_front_of_arm ? BoundaryType::kNone : BoundaryType::kWhiteSolid, road);
        if (lanes == 2) {
            const int mid = B.boundary(arc(c, R, a0, a1), BoundaryType::kWhiteBroken, road);
            inner_lane.push_back(B.lane(arc(c, R - 0.5 * w, a0, a1), {inner}, {mid}, road, false));
            outer_lane.push_back(B.lane(arc(c, R + 0.5 * w, a0, a1), {mid}, {outer}, road, false));
        } else {
            outer_lane.push_back(B.lane(arc(c, R, a0, a1), {inner}, {outer}, road, false));
        }
    }
    const std::size_t m = outer_lane.size();
    for (std::size_t k = 0; k < m; ++k) {
        B.link(outer_lane[k], outer_lane[(k + 1) % m]);
        if (lanes == 2) B.link(inner_lane[k], inner_lane[(k + 1) % m]);
    }
    for (std::size_t i = 0; i < n; ++i) {
        CentrelineRoad tr;  // OSM: the ring as one way per arc between arms, junction=roundabout
        const double a1 = ang[(i + 1) % n] + (i + 1 == n ? 2 * M_PI : 0.0);
        tr.centre_local = arc(c, R, ang[i], a1);
        tr.from_junction = arms[i].junction;
        tr.to_junction = arms[(i + 1) % n].junction;
        tr.lanes_forward = lanes, tr.lanes_backward = 0, tr.oneway = tr.roundabout = true;
        tr.highway = "tertiary";
        B.t_.roads.push_back(std::move(tr));
        // Entries merge into the ring where piece A_i starts; exits leave where piece B_i starts.
        const int entry = outer_lane[2 * i + 1], exit_from = outer_lane[(2 * i + m - 1) % m];
        for (int l : arms[i].in_lanes) {
            const Polyline& p = B.centre(l);
            const Polyline& ring = B.centre(entry);
            B.connect_along(l, entry, hermite(p.back(), end_dir(p, true), ring.front(), end_dir(ring, false), kStep_m),
                            3.5, road);
        }
        for (int l : arms[i].out_lanes) {
            const Polyline& p = B.centre(l);
            const Polyline& ring = B.centre(exit_from);
            B.connect_along(exit_from, l,
                            hermite(ring.back(), end_dir(ring, true), p.front(), end_dir(p, false), kStep_m), 3.5,
                            road);
        }
    }
    B.t_.extra_surface.push_back(junction_pad(arms));  // the approaches between the arms and the ring
}

// A turning circle at a dead end: asphalt, a curb around it and a U-turn lane.
void build_turning_circle(Builder& B, const Arm& arm, const std::string& road) {
    const Eigen::Vector2d away = -arm.out_dir;  // beyond the street's end
    const double r = std::max(arm.half_width_m + 4.5, 10.0);
    const Eigen::Vector2d c = arm.point + (r - arm.half_width_m - 1.0) * away;
    Polygon disc = arc(c, r, 0, 2 * M_PI);
    B.t_.extra_surface.push_back(disc);
    const double entry = std::atan2(-away.y(), -away.x()),
                 half = std::asin(std::min(0.95, (arm.half_width_m + 0.3) / r));
    B.boundary(arc(c, r, entry + half, entry - half + 2 * M_PI), BoundaryType::kCurb, road);
    if (arm.in_lanes.empty() || arm.out_lanes.empty()) return;
    const Polyline& pin = B.centre(arm.in_lanes.back());
    const Polyline& pout = B.centre(arm.out_lanes.back());
    // Round the far side of the circle, counter-clockwise (a left U-turn for right-hand traffic).
    const double rr = r - 2.5;
    const double a0 = std::atan2(pin.back().y() - c.y(), pin.back().x() - c.x());
    const double a1 = std::atan2(pout.front().y() - c.y(), pout.front().x() - c.x());
    Polyline loop{pin.back()};
    for (const auto& p : arc(c, rr, a0 + 0.3, a1 - 0.3)) loop.push_back(p);
    loop.push_back(pout.front());
    B.connect_along(arm.in_lanes.back(), arm.out_lanes.back(), resample(loop, kStep_m), 3.5, road);
}

Polyline street_curve(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const GraphEdge& e) {
    const double len = (b - a).norm();
    const Eigen::Vector2d d = (b - a) / len, n(-d.y(), d.x());
    const int k = std::max(2, static_cast<int>(std::ceil(len / kStep_m)));
    Polyline out;
    for (int i = 0; i <= k; ++i) {
        const double t = static_cast<double>(i) / k;
        const double f = e.bend_kind == 0 ? std::sin(M_PI * t) : 0.5 * std::sin(2 * M_PI * t);
        out.push_back(a + t * (b - a) + e.bend * len * f * n);
    }
    return out;
}

}  // namespace

Town build_town(const Layout& lay, const TownConfig& cfg, Rng& rng) {
    (void)cfg;
    Town town;
    Builder B(town, rng);
    const std::size_t nn = lay.nodes.size();
    std::vector<int> deg(nn, 0);
    std::vector<double> half(nn, 0.0);
    for (const GraphEdge& e : lay.edges)
        for (int v : {e.a, e.b}) {
            ++deg[static_cast<std::size_t>(v)];
            const double hw = e.oneway ? 0.5 * e.lanes_forward * e.lane_width_m
                                       : e.two_way_half_width_m() + (e.taper ? e.lane_width_m : 0);
            half[static_cast<std::size_t>(v)] = std::max(half[static_cast<std::size_t>(v)], hw);
        }
    const double ring_r = rng.uniform(14, 18);
    const int ring_lanes = rng.chance(0.4) ? 2 : 1;
    std::vector<double> trim(nn, 0.0);
    for (std::size_t v = 0; v < nn; ++v) {
        if (lay.is_roundabout(static_cast<int>(v)))
            trim[v] = ring_r + 0.5 * ring_lanes * 4.0 + 9.0;
        else if (deg[v] >= 2)
            trim[v] = half[v] + rng.uniform(4, 7);
    }
    town.junctions = lay.nodes;
    std::vector<std::vector<Arm>> arms(nn);
    for (std::size_t i = 0; i < lay.edges.size(); ++i) {
        const GraphEdge& e = lay.edges[i];
        const Polyline full =
            street_curve(lay.nodes[static_cast<std::size_t>(e.a)], lay.nodes[static_cast<std::size_t>(e.b)], e);
        const std::vector<double> s = arc_lengths(full);
        const double ta = trim[static_cast<std::size_t>(e.a)], tb = trim[static_cast<std::size_t>(e.b)];
        if (s.back() - ta - tb < 10) throw Error("town: a street is shorter than its junctions (blocks too short)");
        const Polyline c = resample(sub_line(full, s, ta, s.back() - tb), kStep_m);
        Arm at_a, at_b;
        build_street(B, e, c, "road-" + std::to_string(i), at_a, at_b);
        arms[static_cast<std::size_t>(e.a)].push_back(at_a);
        arms[static_cast<std::size_t>(e.b)].push_back(at_b);
        CentrelineRoad tr;
        tr.centre_local = full;
        tr.from_junction = e.a, tr.to_junction = e.b;
        tr.lanes_forward = e.lanes_forward, tr.lanes_backward = e.oneway ? 0 : e.lanes_backward;
        // The bike lanes count, one each way, as in the roads derived from the real maps' lane graphs.
        if (e.cycle_track_side != 0) ++tr.lanes_forward, ++tr.lanes_backward;
        tr.oneway = e.oneway;
        tr.highway = e.highway;
        town.roads.push_back(std::move(tr));
    }
    // Arms of a roundabout end on its ring in OSM: new junctions at the ring, the arm ways cut there. (A
    // county's towns share the ring's radius and lane count.)
    for (const int ring : lay.roundabout_nodes) {
        const auto rn = static_cast<std::size_t>(ring);
        const Eigen::Vector2d c = lay.nodes[rn];
        std::vector<std::size_t> arm_roads;
        for (std::size_t r = 0; r < town.roads.size(); ++r)
            if (town.roads[r].from_junction == ring || town.roads[r].to_junction == ring) arm_roads.push_back(r);
        const int first = static_cast<int>(town.junctions.size());
        // arms[rn] were collected in street order, as arm_roads (roads 0 .. edges - 1 are the streets).
        for (std::size_t k = 0; k < arm_roads.size(); ++k) arms[rn][k].junction = first + static_cast<int>(k);
        for (std::size_t k = 0; k < arm_roads.size(); ++k) {
            CentrelineRoad& t = town.roads[arm_roads[k]];
            const bool at_start = t.from_junction == ring;
            Polyline p = at_start ? t.centre_local : reversed(t.centre_local);
            std::size_t cut = 0;
            while (cut + 1 < p.size() && (p[cut] - c).norm() < ring_r) ++cut;
            const Eigen::Vector2d on_ring = c + ring_r * (p[cut] - c).normalized();
            Polyline q{on_ring};
            q.insert(q.end(), p.begin() + static_cast<long>(cut) + 1, p.end());
            t.centre_local = at_start ? q : reversed(q);
            (at_start ? t.from_junction : t.to_junction) = first + static_cast<int>(k);
            town.junctions.push_back(on_ring);
        }
        build_roundabout(B, c, ring_r, ring_lanes, arms[rn], "junction-" + std::to_string(rn));
    }
    for (std::size_t v = 0; v < nn; ++v) {
        if (lay.is_roundabout(static_cast<int>(v)) || arms[v].empty()) continue;
        const std::string road = "junction-" + std::to_string(v);
        if (arms[v].size() == 1) {
            build_turning_circle(B, arms[v][0], road);
        } else {
            connect_junction(B, arms[v], road);
            town.extra_surface.push_back(junction_pad(arms[v]));
        }
    }
    // Dead ends: the OSM way ends at the street's end, not at the turning circle's centre.
    auto dead_end = [&](int j) { return j >= 0 && j < static_cast<int>(nn) && deg[static_cast<std::size_t>(j)] == 1; };
    for (CentrelineRoad& t : town.roads) {
        if (dead_end(t.to_junction)) t.to_junction = -1;
        if (dead_end(t.from_junction)) t.from_junction = -1;
    }
    return town;
}

}  // namespace host::world::detail
