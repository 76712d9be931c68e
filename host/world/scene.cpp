#include <algorithm>
#include <cmath>

#include "host/world/scene.h"
#include "host/world/scene_detail.h"

namespace host::world {

using detail::LaneInfo;

BoxGrid::BoxGrid(const std::vector<Eigen::Vector2d>& lo, const std::vector<Eigen::Vector2d>& hi, double cell_m)
    : cell_m_(cell_m), lo_(lo), hi_(hi) {
    // Only the cells that hold an item are stored (sorted keys, items per key), so memory and the items per cell
    // stay the same however far apart the items lie: a dense grid over the bounding box had to grow its cells
    // with the extent (a 300 km motorway), and every query then scanned more items.
    std::vector<std::pair<std::uint64_t, int>> entries;
    for (std::size_t i = 0; i < lo.size(); ++i) {
        const CellRange r = cells_of(lo[i], hi[i]);
        // A box over more cells than this (a 10 km diagonal lane's box at 32 m cells is 1e5) is checked by every
        // query instead: its cells would cost more memory than scanning it does.
        if ((r.x1 - r.x0 + 1) * (r.y1 - r.y0 + 1) > (1 << 17)) {
            oversize_.push_back(static_cast<int>(i));
            continue;
        }
        for (std::int64_t y = r.y0; y <= r.y1; ++y)
            for (std::int64_t x = r.x0; x <= r.x1; ++x) entries.emplace_back(key(x, y), static_cast<int>(i));
    }
    std::sort(entries.begin(), entries.end());
    items_.reserve(entries.size());
    for (std::size_t k = 0; k < entries.size(); ++k) {
        if (k == 0 || entries[k].first != entries[k - 1].first) {
            keys_.push_back(entries[k].first);
            start_.push_back(static_cast<int>(k));
        }
        items_.push_back(entries[k].second);
    }
    start_.push_back(static_cast<int>(entries.size()));
}

BoxGrid::CellRange BoxGrid::cells_of(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
    auto cell = [&](double v) { return static_cast<std::int64_t>(std::floor(v / cell_m_)); };
    return {cell(lo.x()), cell(lo.y()), cell(hi.x()), cell(hi.y())};
}

std::uint64_t BoxGrid::key(std::int64_t x, std::int64_t y) {
    return (static_cast<std::uint64_t>(y) << 32) ^ (static_cast<std::uint64_t>(x) & 0xffffffffu);
}

void BoxGrid::query(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, std::vector<int>& out) const {
    out.clear();
    auto meets = [&](int i) {
        const auto ii = static_cast<std::size_t>(i);
        return lo_[ii].x() <= hi.x() && hi_[ii].x() >= lo.x() && lo_[ii].y() <= hi.y() && hi_[ii].y() >= lo.y();
    };
    const CellRange r = keys_.empty() ? CellRange{0, 0, -1, -1} : cells_of(lo, hi);
    // A query box over more cells than are occupied (a whole-region query) scans the items instead.
    if (static_cast<double>(r.x1 - r.x0 + 1) * static_cast<double>(r.y1 - r.y0 + 1) >
        static_cast<double>(keys_.size())) {
        for (std::size_t i = 0; i < lo_.size(); ++i)
            if (meets(static_cast<int>(i))) out.push_back(static_cast<int>(i));
        return;
    }
    for (int i : oversize_)
        if (meets(i)) out.push_back(i);
    for (std::int64_t y = r.y0; y <= r.y1; ++y)
        for (std::int64_t x = r.x0; x <= r.x1; ++x) {
            const auto it = std::lower_bound(keys_.begin(), keys_.end(), key(x, y));
            if (it == keys_.end() || *it != key(x, y)) continue;
            const auto c = static_cast<std::size_t>(it - keys_.begin());
            for (int k = start_[c]; k < start_[c + 1]; ++k) {
                const int i = items_[static_cast<std::size_t>(k)];
                if (meets(i)) out.push_back(i);
            }
        }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

namespace detail {

std::uint64_t fnv1a(const std::string& text) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : text) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

double LaneInfo::width_m(double s_m) const {
    if (left.size() < 2 || right.size() < 2) return 3.5;
    const Eigen::Vector2d c = point_at(centre, s, s_m);
    return std::clamp(distance_to(left, c) + distance_to(right, c), 1.0, 8.0);
}

namespace {
// The boundaries of one lane side joined into one chain oriented along dir.
Polyline side_chain(const hdmap::Map& map, const std::vector<int>& ids, const Eigen::Vector2d& dir) {
    Polyline chain;
    for (int id : ids) {
        if (id < 0 || static_cast<std::size_t>(id) >= map.boundaries.size()) continue;
        Polyline pts = map.boundaries[static_cast<std::size_t>(id)].points_local;
        if (pts.size() < 2) continue;
        if (chain.empty()) {
            if ((pts.back() - pts.front()).dot(dir) < 0) std::reverse(pts.begin(), pts.end());
        } else if ((pts.back() - chain.back()).norm() < (pts.front() - chain.back()).norm()) {
            std::reverse(pts.begin(), pts.end());
        }
        chain.insert(chain.end(), pts.begin(), pts.end());
    }
    return chain;
}

Eigen::Vector2d lane_direction(const hdmap::Map& map, const hdmap::Lane& lane) {
    if (lane.centerline_local.size() >= 2) return lane.centerline_local.back() - lane.centerline_local.front();
    for (int id : lane.left) {
        const auto& p = map.boundaries[static_cast<std::size_t>(id)].points_local;
        if (p.size() >= 2) return p.back() - p.front();
    }
    return {1.0, 0.0};
}

Polyline mid_line(const Polyline& a, const Polyline& b) {
    const double la = length_m(a), lb = length_m(b);
    const int n = std::max(2, static_cast<int>(std::ceil(std::max(la, lb))) + 1);
    const std::vector<double> sa = arc_lengths(a), sb = arc_lengths(b);
    Polyline out;
    for (int k = 0; k < n; ++k) {
        const double t = static_cast<double>(k) / (n - 1);
        out.push_back(0.5 * (point_at(a, sa, t * la) + point_at(b, sb, t * lb)));
    }
    return out;
}
}  // namespace

std::vector<LaneInfo> lane_infos(const hdmap::Map& map) {
    std::vector<LaneInfo> out(map.lanes.size());
    for (std::size_t i = 0; i < map.lanes.size(); ++i) {
        const hdmap::Lane& lane = map.lanes[i];
        LaneInfo& info = out[i];
        const Eigen::Vector2d dir = lane_direction(map, lane);
        info.left = side_chain(map, lane.left, dir);
        info.right = side_chain(map, lane.right, dir);
        if (lane.centerline_local.size() >= 2) {
            info.centre = lane.centerline_local;
        } else if (info.left.size() >= 2 && info.right.size() >= 2) {
            info.centre = mid_line(info.left, info.right);
        }
        info.s = arc_lengths(info.centre);
        info.length_m = info.s.empty() ? 0.0 : info.s.back();
        info.intersection = lane.is_intersection;
        info.kind = lane.kind;
        for (int succ : lane.successors) {
            const hdmap::Lane& next = map.lanes[static_cast<std::size_t>(succ)];
            if (next.is_intersection) info.ends_at_junction = true;
        }
        if (lane.successors.size() >= 2) info.ends_at_junction = true;
    }
    for (std::size_t i = 0; i < map.lanes.size(); ++i) {
        if (!map.lanes[i].is_intersection && map.lanes[i].successors.size() < 2) continue;
        for (int succ : map.lanes[i].successors)
            if (!map.lanes[static_cast<std::size_t>(succ)].is_intersection)
                out[static_cast<std::size_t>(succ)].starts_at_junction = true;
    }
    return out;
}

}  // namespace detail

std::vector<Polygon> lane_polygons(const hdmap::Map& map) {
    std::vector<Polygon> out;
    for (const LaneInfo& info : detail::lane_infos(map)) {
        if (info.left.size() < 2 || info.right.size() < 2) continue;
        Polygon poly = info.left;
        poly.insert(poly.end(), info.right.rbegin(), info.right.rend());
        out.push_back(std::move(poly));
    }
    return out;
}

std::vector<Polyline> lane_centrelines(const hdmap::Map& map) {
    std::vector<Polyline> out;
    for (detail::LaneInfo& info : detail::lane_infos(map)) out.push_back(std::move(info.centre));
    return out;
}

namespace {

Style make_style(Rng& rng) {
    Style st;
    const double tone = rng.uniform(-1, 1);  // darker fresh asphalt vs light old concrete-like
    const float a = static_cast<float>(rng.uniform(72, 118) + 10 * tone);
    const float warm = static_cast<float>(rng.uniform(-5, 6));
    st.asphalt = {a + warm, a + 0.5f * warm, a - warm + static_cast<float>(rng.uniform(0, 6))};
    st.asphalt_old = st.asphalt * static_cast<float>(rng.uniform(1.08, 1.3));
    st.grass = {static_cast<float>(rng.uniform(72, 100)), static_cast<float>(rng.uniform(84, 106)),
                static_cast<float>(rng.uniform(58, 76))};
    st.soil = {static_cast<float>(rng.uniform(120, 160)), static_cast<float>(rng.uniform(110, 145)),
               static_cast<float>(rng.uniform(85, 115))};
    const float sw = static_cast<float>(rng.uniform(140, 190));
    st.sidewalk = {sw, sw - 2, sw - 6};
    st.kerb = st.sidewalk * 1.1f;
    const float w = static_cast<float>(rng.uniform(205, 240));
    st.white = {w, w, w - 4};
    st.yellow = {static_cast<float>(rng.uniform(195, 230)), static_cast<float>(rng.uniform(160, 190)),
                 static_cast<float>(rng.uniform(50, 95))};
    st.sidewalk_width_m = rng.uniform(1.5, 4.0);
    st.kerb_width_m = rng.uniform(0.2, 0.35);
    st.sun_azimuth_rad = rng.uniform(0, 2 * M_PI);
    st.sun_elevation_rad = rng.uniform(0.55, 1.15);
    const double lean = rng.uniform(0.0, 0.18), lean_dir = rng.uniform(0, 2 * M_PI);
    st.lean_m_per_m = {lean * std::cos(lean_dir), lean * std::sin(lean_dir)};
    st.shadow_darkness = rng.uniform(0.4, 0.62);
    st.grass_share = rng.uniform(0.3, 0.9);
    return st;
}

// Dashes and gaps per road: patterns seen in Germany (3/6, 6/12), the US (3/9, 10 ft / 30 ft) and city
// streets (2/4, 4/8), each jittered.
void road_pattern(Rng& rng, double jitter, double& dash_m, double& gap_m) {
    static const double kPatterns[][2] = {{3, 6}, {3, 9}, {2, 4}, {4, 8}, {6, 12}, {3, 6}};
    const auto& p = kPatterns[rng.uniform_int(0, 5)];
    dash_m = p[0] * (1 + rng.uniform(-jitter, jitter));
    gap_m = p[1] * (1 + rng.uniform(-jitter, jitter));
}

void paint_pieces(const Polyline& line, double on_m, double off_m, double phase_m, double width_m, bool yellow,
                  float strength, const SceneConfig& cfg, Rng& rng, std::vector<PaintStroke>& out) {
    const std::vector<double> s = arc_lengths(line);
    const double total = s.back();
    for (double s0 = -phase_m; s0 < total; s0 += on_m + off_m) {
        const double a = std::max(0.0, s0), b = std::min(total, s0 + on_m);
        if (b - a < 0.25) continue;
        const float piece = strength * static_cast<float>(rng.uniform(0.75, 1.0));
        if (rng.chance(cfg.missing_dash_prob)) continue;
        out.push_back({sub_line(line, s, a, b), width_m, yellow, piece});
    }
}

void paint_boundaries(const hdmap::Map& map, const SceneConfig& cfg, Scene& scene) {
    for (std::size_t i = 0; i < map.boundaries.size(); ++i) {
        const hdmap::Boundary& b = map.boundaries[i];
        if (b.points_local.size() < 2) continue;
        if (b.lane_class() || b.type == hdmap::BoundaryType::kCurb)
            scene.road_strokes.push_back({b.points_local, 2 * cfg.boundary_buffer_m, false, 1.0f});
        if (!b.lane_class()) continue;
        // Dash pattern and paint width belong to the road; wear to the single line.
        const std::uint64_t road_key = b.road_id.empty() ? i : detail::fnv1a(b.road_id);
        Rng road_rng(hash_seed(cfg.seed, {11, road_key}));
        double dash_m = 3, gap_m = 6;
        road_pattern(road_rng, cfg.dash_jitter, dash_m, gap_m);
        const double width_m = road_rng.uniform(cfg.paint_width_min_m, cfg.paint_width_max_m);
        Rng rng(hash_seed(cfg.seed, {12, i}));
        const float strength = static_cast<float>(rng.uniform(cfg.paint_strength_min, 1.0));
        const bool yellow = b.lane_class() == hdmap::LaneClass::kYellow;
        // Solid lines are cut into 8 m pieces so that wear (and a missing piece) varies along them.
        switch (b.type) {
            case hdmap::BoundaryType::kWhiteBroken:
            case hdmap::BoundaryType::kYellowBroken:
                paint_pieces(b.points_local, dash_m, gap_m, rng.uniform(0, dash_m + gap_m), width_m, yellow, strength,
                             cfg, rng, scene.lane_paint);
                break;
            case hdmap::BoundaryType::kDoubleYellow: {
                const double half_gap_m = 0.5 * width_m + rng.uniform(0.05, 0.1);
                for (double side : {-1.0, 1.0})
                    paint_pieces(offset_line(b.points_local, side * half_gap_m), 8.0, 0.0, 0.0, width_m, true, strength,
                                 cfg, rng, scene.lane_paint);
                break;
            }
            default: paint_pieces(b.points_local, 8.0, 0.0, 0.0, width_m, yellow, strength, cfg, rng, scene.lane_paint);
        }
    }
}

template <class T, class F>
BoxGrid index_of(const std::vector<T>& items, F&& pad_and_points) {
    std::vector<Eigen::Vector2d> lo, hi;
    lo.reserve(items.size());
    hi.reserve(items.size());
    for (const T& it : items) {
        Eigen::Vector2d mn(1e300, 1e300), mx(-1e300, -1e300);
        const double pad = pad_and_points(it, mn, mx);
        lo.push_back(mn.array() - pad);
        hi.push_back(mx.array() + pad);
    }
    return BoxGrid(lo, hi);
}

void grow(const Polyline& pts, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
    for (const auto& p : pts) mn = mn.cwiseMin(p), mx = mx.cwiseMax(p);
}

void build_indices(Scene& sc) {
    auto poly = [](const Polygon& p, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        grow(p, mn, mx);
        return 0.0;
    };
    auto stroke = [](const PaintStroke& p, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        grow(p.points, mn, mx);
        return p.width_m;
    };
    sc.road_index = index_of(sc.road_polygons, poly);
    sc.stroke_index = index_of(sc.road_strokes, stroke);
    sc.paint_index = index_of(sc.lane_paint, stroke);
    sc.track_index = index_of(sc.wheel_tracks, stroke);
    sc.distractor_index = index_of(sc.distractors, [](const PaintPolygon& p, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        grow(p.points, mn, mx);
        return 0.0;
    });
    sc.crack_index = index_of(sc.cracks, poly);
    sc.patch_index = index_of(sc.patches, [](const Patch& p, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        grow(p.points, mn, mx);
        return 0.0;
    });
    // Objects: padded by their shadow and lean (up to ~40 m for tall buildings at a low sun).
    const double shadow_per_m = 1.0 / std::tan(sc.style.sun_elevation_rad) + sc.style.lean_m_per_m.norm();
    sc.vehicle_index = index_of(sc.vehicles, [&](const Vehicle& v, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        mn = mx = v.centre;
        return 0.5 * v.length_m + v.height_m * shadow_per_m;
    });
    sc.tree_index = index_of(sc.trees, [&](const Tree& t, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        mn = mx = t.centre;
        return 1.2 * t.radius_m + t.height_m * shadow_per_m;
    });
    sc.building_index = index_of(sc.buildings, [&](const Building& b, Eigen::Vector2d& mn, Eigen::Vector2d& mx) {
        grow(b.footprint, mn, mx);
        return b.height_m * shadow_per_m;
    });
}

}  // namespace

Scene build_scene(const hdmap::Map& map, const SceneConfig& cfg, const std::vector<Polygon>& extra_surface) {
    Scene scene;
    Rng style_rng(hash_seed(cfg.seed, {1}));
    scene.style = make_style(style_rng);
    scene.surface_gap_close_m = cfg.surface_gap_close_m;
    scene.road_polygons = lane_polygons(map);
    for (const Polygon& p : extra_surface)
        if (p.size() >= 3) scene.road_polygons.push_back(p);
    paint_boundaries(map, cfg, scene);
    if (scene.road_polygons.empty() && scene.road_strokes.empty())
        throw Error("build_scene: the map has no lanes with two sides and no painted boundaries");
    Eigen::Vector2d mn(1e300, 1e300), mx(-1e300, -1e300);
    for (const auto& p : scene.road_polygons) grow(p, mn, mx);
    for (const auto& p : scene.road_strokes) grow(p.points, mn, mx);
    scene.lo_local = mn;
    scene.hi_local = mx;

    const std::vector<LaneInfo> lanes = detail::lane_infos(map);
    const hdmap::SegmentIndex labels(map);
    detail::place_surface_wear(lanes, cfg, scene);
    detail::place_distractors(lanes, labels, cfg, scene);
    detail::place_vehicles(lanes, cfg, scene);
    detail::place_surroundings(lanes, cfg, scene);
    build_indices(scene);
    return scene;
}

}  // namespace host::world
