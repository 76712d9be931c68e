// What lies around the road: buildings, trees and an overpass, placed by their distance to the road surface.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "host/world/scene_detail.h"

namespace host::world::detail {

RoadDistance::RoadDistance(const Scene& sc, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) : lo_(lo) {
    const Eigen::Vector2d ext = hi - lo;
    // 1 m cells, coarser for regions beyond ~16 km^2 (memory stays below ~100 MB).
    res_m_ = std::max(1.0, std::sqrt(ext.prod() / 16e6));
    const int w = static_cast<int>(std::ceil(ext.x() / res_m_)) + 1,
              h = static_cast<int>(std::ceil(ext.y() / res_m_)) + 1;
    cv::Mat road(h, w, CV_8U, cv::Scalar(255));
    auto px = [&](const Eigen::Vector2d& p) {
        const cv::Point2f c = cell(p);
        return cv::Point(static_cast<int>(std::lround(c.x * 16)), static_cast<int>(std::lround(c.y * 16)));
    };
    for (const Polygon& poly : sc.road_polygons) {
        std::vector<cv::Point> pts;
        for (const auto& p : poly) pts.push_back(px(p));
        cv::fillPoly(road, std::vector<std::vector<cv::Point>>{pts}, cv::Scalar(0), cv::LINE_8, 4);
    }
    for (const PaintStroke& s : sc.road_strokes) {
        std::vector<cv::Point> pts;
        for (const auto& p : s.points) pts.push_back(px(p));
        cv::polylines(road, pts, false, cv::Scalar(0), std::max(1, static_cast<int>(s.width_m / res_m_)), cv::LINE_8,
                      4);
    }
    cv::distanceTransform(road, dist_, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    dist_ *= res_m_;
    used_ = cv::Mat::zeros(h, w, CV_8U);
}

cv::Point2f RoadDistance::cell(const Eigen::Vector2d& p) const {
    // Row 0 is the south edge here: the grid is only ever addressed through this function.
    return {static_cast<float>((p.x() - lo_.x()) / res_m_), static_cast<float>((p.y() - lo_.y()) / res_m_)};
}

double RoadDistance::at(const Eigen::Vector2d& p) const {
    const cv::Point2f c = cell(p);
    const int x = static_cast<int>(c.x), y = static_cast<int>(c.y);
    if (c.x < 0 || c.y < 0 || x >= dist_.cols || y >= dist_.rows) return 1e9;
    return dist_.at<float>(y, x);
}

Eigen::Vector2d RoadDistance::gradient(const Eigen::Vector2d& p) const {
    const double h = 2.0 * res_m_;
    Eigen::Vector2d g(at(p + Eigen::Vector2d(h, 0)) - at(p - Eigen::Vector2d(h, 0)),
                      at(p + Eigen::Vector2d(0, h)) - at(p - Eigen::Vector2d(0, h)));
    return g.norm() > 1e-9 ? Eigen::Vector2d(g.normalized()) : Eigen::Vector2d(1, 0);
}

bool RoadDistance::free(const Polygon& poly) const {
    Eigen::Vector2d mn = poly[0], mx = poly[0];
    for (const auto& p : poly) mn = mn.cwiseMin(p), mx = mx.cwiseMax(p);
    const cv::Point2f a = cell(mn), b = cell(mx);
    if (a.x < 0 || a.y < 0 || b.x >= used_.cols - 1 || b.y >= used_.rows - 1) return false;
    const cv::Rect r(static_cast<int>(a.x), static_cast<int>(a.y), static_cast<int>(b.x - a.x) + 2,
                     static_cast<int>(b.y - a.y) + 2);
    return cv::countNonZero(used_(r)) == 0;
}

void RoadDistance::occupy(const Polygon& poly) {
    std::vector<cv::Point> pts;
    for (const auto& p : poly) {
        const cv::Point2f c = cell(p);
        pts.emplace_back(static_cast<int>(c.x), static_cast<int>(c.y));
    }
    cv::fillConvexPoly(used_, pts, cv::Scalar(255));
    // A yard around every building keeps the next one apart.
    cv::polylines(used_, pts, true, cv::Scalar(255), 3);
}

namespace {

double road_length_km(const std::vector<LaneInfo>& lanes) {
    double m = 0;
    for (const LaneInfo& l : lanes)
        if (!l.intersection) m += l.length_m;
    return m / 1000.0 / 2.0;  // about two lanes per road
}

Eigen::Vector3f roof_colour(Rng& rng) {
    const double r = rng.uniform();
    if (r < 0.35) {  // grey flat roofs (gravel, membrane)
        const float g = static_cast<float>(rng.uniform(110, 200));
        return {g, g, g - static_cast<float>(rng.uniform(0, 8))};
    }
    if (r < 0.65)
        return {static_cast<float>(rng.uniform(125, 160)), static_cast<float>(rng.uniform(75, 100)),
                static_cast<float>(rng.uniform(62, 85))};  // weathered clay tiles
    if (r < 0.85) {                                        // dark slate / bitumen
        const float g = static_cast<float>(rng.uniform(45, 80));
        return {g, g + 2, g + 6};
    }
    return {static_cast<float>(rng.uniform(150, 200)), static_cast<float>(rng.uniform(140, 180)),
            static_cast<float>(rng.uniform(110, 150))};  // light, weathered
}

void place_buildings(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc, RoadDistance& dist,
                     Rng& rng) {
    const int target = static_cast<int>(cfg.buildings_per_km_road * road_length_km(lanes));
    const Eigen::Vector2d lo = sc.lo_local.array() - 40.0, ext = (sc.hi_local - sc.lo_local).array() + 80.0;
    const double setback_min = sc.style.sidewalk_width_m + 0.5;
    for (int tries = 0, placed = 0; placed < target && tries < 40 * target; ++tries) {
        const Eigen::Vector2d p = lo + Eigen::Vector2d(rng.uniform() * ext.x(), rng.uniform() * ext.y());
        const double d = dist.at(p);
        if (d < 6 || d > 45) continue;
        const Eigen::Vector2d away = dist.gradient(p);
        const Eigen::Vector2d along(-away.y(), away.x());
        const double hl = rng.uniform(4, 15), hw = rng.uniform(4, 11);
        Building b;
        b.footprint = oriented_rect(p, along, hl, hw);
        bool ok = true;
        for (const auto& q : b.footprint) ok = ok && dist.at(q) >= setback_min;
        if (!ok || dist.at(p) < hw + setback_min - 1.0 || !dist.free(b.footprint)) continue;
        dist.occupy(b.footprint);
        // Most buildings are low; a few tall ones lean (off-nadir view) and cast long shadows over the road.
        b.height_m = rng.chance(0.15) ? rng.uniform(15, 45) : rng.uniform(4, 14);
        b.roof_rgb = roof_colour(rng);
        b.roof_style = rng.chance(0.35) ? 1 : 0;
        sc.buildings.push_back(std::move(b));
        ++placed;
    }
}

void place_trees(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc, const RoadDistance& dist,
                 Rng& rng) {
    const int target = static_cast<int>(cfg.trees_per_km_road * road_length_km(lanes));
    const Eigen::Vector2d lo = sc.lo_local.array() - 30.0, ext = (sc.hi_local - sc.lo_local).array() + 60.0;
    for (int tries = 0, placed = 0; placed < target && tries < 40 * target; ++tries) {
        const Eigen::Vector2d p = lo + Eigen::Vector2d(rng.uniform() * ext.x(), rng.uniform() * ext.y());
        const double d = dist.at(p);
        Tree t;
        t.radius_m = rng.uniform(1.8, 5.0);
        // Street trees: trunks beside the kerb; canopies reach over the road edge.
        if (d < 0.6 * t.radius_m + 1.0 || d > 14 || !dist.free(oriented_rect(p, {1, 0}, 1, 1))) continue;
        bool crowded = false;
        for (std::size_t k = sc.trees.size() > 60 ? sc.trees.size() - 60 : 0; k < sc.trees.size(); ++k)
            crowded = crowded || (sc.trees[k].centre - p).norm() < 0.8 * (sc.trees[k].radius_m + t.radius_m);
        if (crowded) continue;
        t.centre = p;
        t.height_m = rng.uniform(5, 15);
        t.shape_seed = static_cast<std::uint32_t>(rng.next());
        t.rgb = {static_cast<float>(rng.uniform(40, 80)), static_cast<float>(rng.uniform(60, 95)),
                 static_cast<float>(rng.uniform(30, 50))};
        sc.trees.push_back(t);
        ++placed;
        // Trees come in rows and clumps: try a neighbour along the same kerb next.
        if (rng.chance(0.6)) {
            const Eigen::Vector2d away = dist.gradient(p);
            const Eigen::Vector2d q = p + rng.uniform(7, 12) * Eigen::Vector2d(-away.y(), away.x());
            Tree n = t;
            n.centre = q;
            n.shape_seed = static_cast<std::uint32_t>(rng.next());
            if (dist.at(q) > 0.6 * n.radius_m + 1.0 && dist.at(q) < 14) sc.trees.push_back(n), ++placed;
        }
    }
}

void place_overpass(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc, Rng& rng) {
    if (!rng.chance(cfg.overpass_prob)) return;
    double total = 0;
    for (const LaneInfo& l : lanes)
        if (!l.intersection && l.length_m > 40) total += l.length_m;
    if (total <= 0) return;
    double pick = rng.uniform(0, total);
    for (const LaneInfo& l : lanes) {
        if (l.intersection || l.length_m <= 40) continue;
        if ((pick -= l.length_m) > 0) continue;
        const double s = rng.uniform(15, l.length_m - 15);
        const Eigen::Vector2d p = point_at(l.centre, l.s, s), d = tangent_at(l.centre, l.s, s);
        const double ang = std::atan2(d.y(), d.x()) + M_PI / 2 + rng.uniform(-0.45, 0.45);
        const Eigen::Vector2d dir(std::cos(ang), std::sin(ang));
        const double half = rng.uniform(40, 90);
        sc.overpasses.push_back({p - half * dir, p + half * dir, rng.uniform(10, 16), rng.uniform(6, 9)});
        return;
    }
}

}  // namespace

void place_surroundings(const std::vector<LaneInfo>& lanes, const SceneConfig& cfg, Scene& sc) {
    RoadDistance dist(sc, sc.lo_local.array() - 60.0, sc.hi_local.array() + 60.0);
    Rng rng(hash_seed(cfg.seed, {51}));
    place_buildings(lanes, cfg, sc, dist, rng);
    place_trees(lanes, cfg, sc, dist, rng);
    place_overpass(lanes, cfg, sc, rng);
}

}  // namespace host::world::detail
