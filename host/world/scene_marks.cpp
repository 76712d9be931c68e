// Distractor paint (stop lines, zebra crossings, arrows, text), vehicles and surface wear on the lanes.
#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "host/world/scene_detail.h"

namespace host::world::detail {

Polygon oriented_rect(const Eigen::Vector2d& c, const Eigen::Vector2d& d, double hl, double hw) {
    const Eigen::Vector2d n(-d.y(), d.x());
    return {c - hl * d - hw * n, c + hl * d - hw * n, c + hl * d + hw * n, c - hl * d + hw * n};
}

namespace {

double seg_seg_distance(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                        const Eigen::Vector2d& d) {
    auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); };
    const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a), d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
    if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0.0;
    return std::min({distance_to_segment(a, b, c), distance_to_segment(a, b, d), distance_to_segment(c, d, a),
                     distance_to_segment(c, d, b)});
}

bool inside(const Polygon& poly, const Eigen::Vector2d& p) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
            p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
            in = !in;
    }
    return in;
}

}  // namespace

bool clear_of_labels(const hdmap::SegmentIndex& labels, const Polygon& poly, double clearance_m) {
    Eigen::Vector2d mn = poly[0], mx = poly[0];
    for (const auto& p : poly) mn = mn.cwiseMin(p), mx = mx.cwiseMax(p);
    for (int k : labels.query(mn.array() - clearance_m, mx.array() + clearance_m)) {
        const auto& seg = labels.segments()[static_cast<std::size_t>(k)];
        if (inside(poly, seg.a_local)) return false;
        for (std::size_t i = 0; i < poly.size(); ++i)
            if (seg_seg_distance(poly[i], poly[(i + 1) % poly.size()], seg.a_local, seg.b_local) < clearance_m)
                return false;
    }
    return true;
}

namespace {

struct Frame {  // a lane's local frame at a station: position, direction, left normal, half widths
    Eigen::Vector2d p, d, n;
    double left_m = 1.75, right_m = 1.75;
};

Frame frame_at(const LaneInfo& lane, double s_m) {
    Frame f;
    f.p = point_at(lane.centre, lane.s, s_m);
    f.d = tangent_at(lane.centre, lane.s, s_m);
    f.n = {-f.d.y(), f.d.x()};
    if (lane.left.size() >= 2) f.left_m = std::clamp(distance_to(lane.left, f.p), 0.8, 4.0);
    if (lane.right.size() >= 2) f.right_m = std::clamp(distance_to(lane.right, f.p), 0.8, 4.0);
    return f;
}

void add_mark(Scene& sc, const hdmap::SegmentIndex& labels, const SceneConfig& cfg, Polygon poly, float strength,
              bool yellow = false) {
    if (clear_of_labels(labels, poly, cfg.distractor_clearance_m))
        sc.distractors.push_back({std::move(poly), yellow, strength});
}

// A rectangle across the lane at station s_m, long_m along the lane, inset from both sides.
void across(Scene& sc, const hdmap::SegmentIndex& labels, const SceneConfig& cfg, const LaneInfo& lane, double s_m,
            double long_m, double inset_m, float strength) {
    const Frame f = frame_at(lane, s_m);
    const double a = f.left_m - inset_m, b = f.right_m - inset_m;
    if (a + b < 0.5) return;
    const Eigen::Vector2d c = f.p + 0.5 * (a - b) * f.n;
    add_mark(sc, labels, cfg, oriented_rect(c, f.d, 0.5 * long_m, 0.5 * (a + b)), strength);
}

void zebra(Scene& sc, const hdmap::SegmentIndex& labels, const SceneConfig& cfg, const LaneInfo& lane, double s_m,
           Rng& rng, float strength) {
    const Frame f = frame_at(lane, s_m);
    const double stripe_m = rng.uniform(0.4, 0.6), gap_m = rng.uniform(0.4, 0.75), long_m = rng.uniform(2.5, 4.0);
    const double inset_m = cfg.distractor_clearance_m + 0.1;
    for (double t = -f.right_m + inset_m; t + stripe_m <= f.left_m - inset_m; t += stripe_m + gap_m)
        add_mark(sc, labels, cfg, oriented_rect(f.p + (t + 0.5 * stripe_m) * f.n, f.d, 0.5 * long_m, 0.5 * stripe_m),
                 strength * static_cast<float>(rng.uniform(0.8, 1.0)));
}

// A straight, left or right arrow pointing along the lane, tip at station s_m.
void arrow(Scene& sc, const hdmap::SegmentIndex& labels, const SceneConfig& cfg, const LaneInfo& lane, double s_m,
           Rng& rng, float strength) {
    const Frame f = frame_at(lane, s_m);
    const double len_m = rng.uniform(3.5, 5.5), shaft_w = rng.uniform(0.15, 0.3), head_l = rng.uniform(1.0, 1.6);
    const double head_w = std::min(rng.uniform(0.5, 0.9), std::min(f.left_m, f.right_m) - 0.7);
    if (head_w < 0.3) return;
    const int kind = rng.uniform_int(0, 2);  // 0 straight, 1 left, 2 right
    const Eigen::Vector2d tail = f.p - len_m * f.d;
    const Eigen::Vector2d mid = f.p - head_l * f.d;
    add_mark(sc, labels, cfg, oriented_rect(0.5 * (tail + mid), f.d, 0.5 * (mid - tail).norm(), 0.5 * shaft_w),
             strength);
    Eigen::Vector2d dir = f.d, base = mid;
    if (kind != 0) {  // a bent arrow: the head turns 45 degrees off the shaft
        const double sgn = kind == 1 ? 1.0 : -1.0;
        dir = (f.d + sgn * f.n).normalized();
        base = mid - 0.4 * head_l * f.d;
    }
    const Eigen::Vector2d n(-dir.y(), dir.x());
    add_mark(sc, labels, cfg, {base - head_w * n, base + head_l * dir, base + head_w * n}, strength);
}

// Text-like marks ("BUS", "STOP", speed numbers): glyphs of 2-4 block strokes in cells along the lane.
void text(Scene& sc, const hdmap::SegmentIndex& labels, const SceneConfig& cfg, const LaneInfo& lane, double s_m,
          Rng& rng, float strength) {
    const Frame f = frame_at(lane, s_m);
    const double glyph_w = std::min(1.2, std::min(f.left_m, f.right_m) - 0.6), glyph_l = rng.uniform(1.6, 2.6);
    if (glyph_w < 0.4) return;
    const double stroke = rng.uniform(0.12, 0.2);
    const int glyphs = rng.uniform_int(2, 4);
    for (int g = 0; g < glyphs; ++g) {
        const Eigen::Vector2d c = f.p - g * (glyph_l + 0.5) * f.d;
        const int strokes = rng.uniform_int(2, 4);
        for (int k = 0; k < strokes; ++k) {
            // Strokes along or across the glyph cell, at one of a few slots: blocky letter shapes.
            const bool along = rng.chance(0.5);
            const double slot = rng.uniform_int(-1, 1) * 0.5;
            const Eigen::Vector2d at =
                along ? Eigen::Vector2d(c + slot * glyph_w * f.n) : Eigen::Vector2d(c + slot * glyph_l * f.d);
            add_mark(sc, labels, cfg,
                     along ? oriented_rect(at, f.d, 0.5 * glyph_l, 0.5 * stroke)
                           : oriented_rect(at, f.n, 0.5 * glyph_w, 0.5 * stroke),
                     strength);
        }
    }
}

}  // namespace

void place_distractors(const std::vector<LaneInfo>& lanes, const hdmap::SegmentIndex& labels, const SceneConfig& cfg,
                       Scene& sc) {
    for (std::size_t i = 0; i < lanes.size(); ++i) {
        const LaneInfo& lane = lanes[i];
        if (lane.intersection || lane.length_m < 12.0 || lane.centre.size() < 2) continue;
        Rng rng(hash_seed(cfg.seed, {21, i}));
        const float strength = static_cast<float>(rng.uniform(0.6, 1.0));
        const double end = lane.length_m;
        if (lane.ends_at_junction) {
            // A crossing is a property of the junction arm: lanes ending near the same spot agree on it.
            const Eigen::Vector2d e = lane.centre.back();
            const auto cell = [](double v) {
                return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v / 30.0)) + (1 << 20));
            };
            Rng arm(hash_seed(cfg.seed, {22, cell(e.x()), cell(e.y())}));
            double s = end - rng.uniform(0.5, 1.5);
            if (arm.chance(cfg.crosswalk_prob)) {
                zebra(sc, labels, cfg, lane, s - 1.6, rng, strength);
                s -= 4.5;
            }
            if (rng.chance(cfg.stop_line_prob) && s > 2)
                across(sc, labels, cfg, lane, s, rng.uniform(0.3, 0.6), cfg.distractor_clearance_m + 0.05, strength);
            if (rng.chance(cfg.arrow_prob) && s > 15)
                arrow(sc, labels, cfg, lane, s - rng.uniform(5, 12), rng, strength);
            if (rng.chance(cfg.text_prob) && s > 30)
                text(sc, labels, cfg, lane, s - rng.uniform(16, 24), rng, strength);
        }
        if (lane.starts_at_junction && rng.chance(0.5 * cfg.crosswalk_prob) && end > 8)
            zebra(sc, labels, cfg, lane, rng.uniform(2.0, 3.0), rng, strength);
        // Marks along long lanes away from junctions too (bus lanes, speed numbers, lane arrows).
        for (double s = rng.uniform(40, 120); s < end - 30; s += rng.uniform(80, 200)) {
            if (rng.chance(0.5))
                arrow(sc, labels, cfg, lane, s, rng, strength);
            else if (rng.chance(cfg.text_prob * 2))
                text(sc, labels, cfg, lane, s, rng, strength);
        }
    }
}

namespace {
// Vehicles on overlapping lanes (junctions, lanelets drawn on top of each other) must not overlap.
class VehicleGrid {
public:
    bool overlaps(const Vehicle& v) const {
        const long long cx = cell(v.centre.x()), cy = cell(v.centre.y());
        for (long long y = cy - 1; y <= cy + 1; ++y)
            for (long long x = cx - 1; x <= cx + 1; ++x) {
                const auto it = cells_.find(key(x, y));
                if (it == cells_.end()) continue;
                for (const Vehicle& o : it->second) {
                    const Eigen::Vector2d d = v.centre - o.centre;
                    const double c = std::cos(o.heading_rad), s = std::sin(o.heading_rad);
                    const double along = std::abs(c * d.x() + s * d.y()), across = std::abs(-s * d.x() + c * d.y());
                    const double reach = 0.5 * std::max(v.length_m, v.width_m);
                    if (along < 0.5 * o.length_m + reach + 0.5 && across < 0.5 * o.width_m + reach + 0.3) return true;
                }
            }
        return false;
    }
    void add(const Vehicle& v) { cells_[key(cell(v.centre.x()), cell(v.centre.y()))].push_back(v); }

private:
    static long long cell(double v) { return static_cast<long long>(std::floor(v / 8.0)); }
    static long long key(long long x, long long y) { return x * 1000003LL + y; }
    std::unordered_map<long long, std::vector<Vehicle>> cells_;
};
}  // namespace

void place_vehicles(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc) {
    if (cfg.vehicles_per_km_lane <= 0) return;
    const double mean_gap_m = 1000.0 / cfg.vehicles_per_km_lane;
    VehicleGrid grid;
    for (std::size_t i = 0; i < lanes.size(); ++i) {
        const LaneInfo& lane = lanes[i];
        if (lane.centre.size() < 2 || lane.length_m < 6) continue;
        const auto& no_cars = cfg.vehicle_free_lane_kinds;
        if (std::find(no_cars.begin(), no_cars.end(), lane.kind) != no_cars.end()) continue;
        Rng rng(hash_seed(cfg.seed, {31, i}));
        // Few vehicles stand inside junctions.
        if (lane.intersection && !rng.chance(0.25)) continue;
        // Traffic queues: a lane is either busy (gaps of a car length or two) or sparse.
        const bool queue = rng.chance(0.25);
        for (double s = rng.uniform(0, mean_gap_m); s < lane.length_m - 3;) {
            Vehicle v;
            const double r = rng.uniform();
            v.kind = r < 0.8 ? 0 : (r < 0.93 ? 1 : 2);
            v.length_m =
                v.kind == 0 ? rng.uniform(3.9, 4.9) : (v.kind == 1 ? rng.uniform(5.0, 6.2) : rng.uniform(8, 12));
            v.width_m =
                v.kind == 0 ? rng.uniform(1.7, 1.9) : (v.kind == 1 ? rng.uniform(1.95, 2.1) : rng.uniform(2.4, 2.55));
            v.height_m = v.kind == 0 ? 1.5 : (v.kind == 1 ? 2.2 : 3.6);
            const Frame f = frame_at(lane, s + 0.5 * v.length_m);
            v.centre = f.p + rng.uniform(-0.25, 0.25) * f.n;
            v.heading_rad = std::atan2(f.d.y(), f.d.x()) + rng.uniform(-0.03, 0.03);
            static const float kColours[][3] = {{230, 230, 228}, {235, 235, 235}, {25, 25, 28},  {40, 40, 45},
                                                {150, 152, 155}, {110, 112, 116}, {170, 30, 30}, {30, 60, 140},
                                                {20, 90, 60},    {200, 200, 205}, {90, 60, 40},  {215, 180, 40}};
            const auto& c = kColours[rng.uniform_int(0, 11)];
            v.rgb = {c[0], c[1], c[2]};
            if (!grid.overlaps(v)) {
                grid.add(v);
                sc.vehicles.push_back(v);
            }
            const double gap = queue ? rng.uniform(1.5, 6.0) : -mean_gap_m * std::log(1.0 - rng.uniform());
            s += v.length_m + std::max(1.5, gap);
        }
    }
}

void place_surface_wear(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc) {
    for (std::size_t i = 0; i < lanes.size(); ++i) {
        const LaneInfo& lane = lanes[i];
        if (lane.centre.size() < 2 || lane.length_m < 2) continue;
        Rng rng(hash_seed(cfg.seed, {41, i}));
        // Wheel tracks: oil and rubber darken two bands per lane (and the middle, from drips).
        const float track = static_cast<float>(rng.uniform(0.03, 0.12));
        for (double off : {-0.85, 0.85})
            sc.wheel_tracks.push_back({offset_line(lane.centre, off), rng.uniform(0.5, 0.8), false, track});
        sc.wheel_tracks.push_back({lane.centre, rng.uniform(0.4, 0.8), false, 0.6f * track});
        if (cfg.patches_per_km_lane > 0)
            for (double s = rng.uniform(0, 1000 / cfg.patches_per_km_lane); s < lane.length_m;
                 s += -1000 / cfg.patches_per_km_lane * std::log(1 - rng.uniform())) {
                const Frame f = frame_at(lane, s);
                Patch p;
                const double r = rng.uniform();
                if (r < 0.15) {  // a manhole or drain cover
                    p.points = oriented_rect(f.p + rng.uniform(-1, 1) * f.n, f.d, 0.35, 0.35);
                    p.gain = static_cast<float>(rng.uniform(0.5, 0.75));
                } else if (r < 0.3) {  // a trench across the road
                    p.points = oriented_rect(f.p, f.d, rng.uniform(0.4, 1.0), rng.uniform(2, 6));
                    p.gain = static_cast<float>(rng.uniform(0.75, 1.3));
                } else {  // a repaired patch
                    const double a = rng.uniform(0.5, 2.5);
                    p.points = oriented_rect(f.p + rng.uniform(-0.8, 0.8) * f.n, f.d, rng.uniform(0.8, 6), a);
                    p.gain = static_cast<float>(rng.chance(0.6) ? rng.uniform(0.72, 0.92) : rng.uniform(1.08, 1.3));
                }
                sc.patches.push_back(std::move(p));
            }
        if (cfg.cracks_per_km_lane > 0)
            for (double s = rng.uniform(0, 1000 / cfg.cracks_per_km_lane); s < lane.length_m;
                 s += -1000 / cfg.cracks_per_km_lane * std::log(1 - rng.uniform())) {
                const Frame f = frame_at(lane, s);
                Polyline c{f.p + rng.uniform(-1.6, 1.6) * f.n};
                double ang = std::atan2(f.d.y(), f.d.x()) + (rng.chance(0.5) ? 0.0 : M_PI / 2) + rng.uniform(-0.4, 0.4);
                const int steps = rng.uniform_int(4, 20);
                for (int k = 0; k < steps; ++k) {
                    ang += rng.uniform(-0.6, 0.6);
                    c.push_back(c.back() + 0.5 * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
                }
                sc.cracks.push_back(std::move(c));
            }
    }
}

}  // namespace host::world::detail
