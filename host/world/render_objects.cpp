// Objects above the ground: vehicles, overpasses, trees and buildings, and the shadows they cast.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "host/world/render_detail.h"
#include "host/world/scene_detail.h"

namespace host::world::detail {
namespace {

template <class F>
void for_items(const BoxGrid& grid, const TileCtx& c, F&& fn) {
    thread_local std::vector<int> ids;
    grid.query(c.lo, c.hi, ids);
    for (int i : ids) fn(static_cast<std::size_t>(i));
}

cv::Scalar rgb_of(const Eigen::Vector3f& v, float k = 1.0f) {
    return cv::Scalar(std::clamp(v.x() * k, 0.f, 255.f), std::clamp(v.y() * k, 0.f, 255.f),
                      std::clamp(v.z() * k, 0.f, 255.f));
}

// A point of a vehicle's own frame (x forward, y left, metres) in the local frame.
Eigen::Vector2d vpt(const Vehicle& v, double x, double y) {
    const double c = std::cos(v.heading_rad), s = std::sin(v.heading_rad);
    return v.centre + Eigen::Vector2d(c * x - s * y, s * x + c * y);
}

Polygon vehicle_box(const Vehicle& v, double x0, double x1, double hw, double chamfer) {
    return {vpt(v, x0 + chamfer, -hw), vpt(v, x1 - chamfer, -hw), vpt(v, x1, -hw + chamfer), vpt(v, x1, hw - chamfer),
            vpt(v, x1 - chamfer, hw),  vpt(v, x0 + chamfer, hw),  vpt(v, x0, hw - chamfer),  vpt(v, x0, -hw + chamfer)};
}

// The region an extruded convex footprint covers when shifted by `shift`: the hull of both copies.
Polygon sweep(const Polygon& base, const Eigen::Vector2d& shift) {
    std::vector<cv::Point2f> pts;
    for (const auto& p : base) {
        pts.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
        pts.emplace_back(static_cast<float>(p.x() + shift.x()), static_cast<float>(p.y() + shift.y()));
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    Polygon out;
    for (const auto& h : hull) out.emplace_back(h.x, h.y);
    return out;
}

Polygon translated(Polygon p, const Eigen::Vector2d& d) {
    for (auto& q : p) q += d;
    return p;
}

// A canopy outline: a circle with lumps, from the tree's own seed.
Polygon canopy(const Tree& t, double scale, const Eigen::Vector2d& shift) {
    Rng rng(t.shape_seed);
    double amp[3], ph[3];
    for (int k = 0; k < 3; ++k) amp[k] = rng.uniform(0.03, 0.12), ph[k] = rng.uniform(0, 2 * M_PI);
    Polygon out;
    for (int i = 0; i < 20; ++i) {
        const double a = 2 * M_PI * i / 20;
        const double r = t.radius_m * scale *
                         (1 + amp[0] * std::sin(3 * a + ph[0]) + amp[1] * std::sin(5 * a + ph[1]) +
                          amp[2] * std::sin(7 * a + ph[2]));
        out.push_back(t.centre + shift + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    return out;
}

Polygon overpass_band(const Overpass& o, double widen_m = 0.0) {
    const Eigen::Vector2d d = (o.b - o.a).normalized();
    return oriented_rect(0.5 * (o.a + o.b), d, 0.5 * (o.b - o.a).norm(), 0.5 * o.width_m + widen_m);
}

}  // namespace

void draw_shadows(const Scene& sc, const TileCtx& c, cv::Mat& shadow) {
    const Eigen::Vector2d sh = shadow_per_m(sc.style);
    const cv::Scalar full(255);
    for_items(sc.vehicle_index, c, [&](std::size_t i) {
        const Vehicle& v = sc.vehicles[i];
        fill(shadow,
             c.pts(sweep(vehicle_box(v, -0.5 * v.length_m, 0.5 * v.length_m, 0.5 * v.width_m, 0.3), v.height_m * sh)),
             full);
    });
    for_items(sc.tree_index, c, [&](std::size_t i) {
        const Tree& t = sc.trees[i];
        // The crown's shadow: the canopy projected from mid-crown height (the trunk's shadow is too thin to see).
        // The crown's shadow starts at the trunk and stretches away from the sun (the crown sits on a trunk).
        fill(shadow, c.pts(sweep(canopy(t, 0.9, 0.3 * t.height_m * sh), 0.45 * t.height_m * sh)), cv::Scalar(220));
    });
    for_items(sc.building_index, c, [&](std::size_t i) {
        const Building& b = sc.buildings[i];
        fill(shadow, c.pts(sweep(b.footprint, b.height_m * sh)), full);
    });
    for (const Overpass& o : sc.overpasses) fill(shadow, c.pts(translated(overpass_band(o), o.height_m * sh)), full);
}

void draw_vehicles(const Scene& sc, const TileCtx& c, cv::Mat& rgb) {
    const cv::Scalar glass(32, 36, 42);
    for_items(sc.vehicle_index, c, [&](std::size_t i) {
        const Vehicle& v = sc.vehicles[i];
        const double L = v.length_m, hw = 0.5 * v.width_m;
        if (v.kind == 2) {  // a truck: cab and a box or trailer of another colour
            fill(rgb, c.pts(vehicle_box(v, 0.28 * L, 0.5 * L, hw, 0.2)), rgb_of(v.rgb));
            fill(rgb, c.pts(vehicle_box(v, 0.40 * L, 0.47 * L, hw * 0.85, 0.05)), glass);
            const float box = v.rgb.x() > 200 ? 0.8f : 1.0f;
            fill(rgb, c.pts(vehicle_box(v, -0.5 * L, 0.26 * L, hw, 0.05)), rgb_of({215, 215, 210}, box));
            return;
        }
        fill(rgb, c.pts(vehicle_box(v, -0.5 * L, 0.5 * L, hw, 0.35)), rgb_of(v.rgb, 0.85f));
        const double f0 = v.kind == 0 ? 0.08 : 0.30, f1 = v.kind == 0 ? 0.27 : 0.40;
        fill(rgb, c.pts(vehicle_box(v, f0 * L, f1 * L, hw * 0.86, 0.15)), glass);                         // windscreen
        if (v.kind == 0) fill(rgb, c.pts(vehicle_box(v, -0.40 * L, -0.29 * L, hw * 0.84, 0.15)), glass);  // rear window
        // The roof catches the light.
        fill(rgb, c.pts(vehicle_box(v, (v.kind == 0 ? -0.29 : -0.48) * L, f0 * L, hw * 0.8, 0.15)),
             rgb_of(v.rgb, 1.05f));
    });
}

void draw_above(const Scene& sc, const TileCtx& c, cv::Mat& rgb) {
    const cv::Size size = rgb.size();
    for (const Overpass& o : sc.overpasses) {
        fill(rgb, c.pts(overpass_band(o, 0.4)), cv::Scalar(120, 120, 118));
        fill(rgb, c.pts(overpass_band(o)), cv::Scalar(104, 104, 106));
        const Eigen::Vector2d d = (o.b - o.a).normalized(), n(-d.y(), d.x());
        for (double side : {-1.0, 1.0}) {  // parapets
            const Polyline edge{o.a + side * (0.5 * o.width_m - 0.2) * n, o.b + side * (0.5 * o.width_m - 0.2) * n};
            cv::polylines(rgb, c.pts(edge), false, cv::Scalar(175, 175, 170),
                          std::max(1, static_cast<int>(c.m_to_px(0.35))), cv::LINE_AA, kShift);
        }
    }
    // Canopies: a shaded crown, a lit cap towards the sun, then leaf texture from the noise fields.
    cv::Mat leaf(size, CV_8U, cv::Scalar(0));
    const Eigen::Vector2d to_sun = -shadow_per_m(sc.style).normalized();
    for_items(sc.tree_index, c, [&](std::size_t i) {
        const Tree& t = sc.trees[i];
        const std::vector<cv::Point> crown = c.pts(canopy(t, 1.0, Eigen::Vector2d::Zero()));
        fill(rgb, crown, rgb_of(t.rgb, 0.8f));
        fill(rgb, c.pts(canopy(t, 0.62, 0.28 * t.radius_m * to_sun)), rgb_of(t.rgb, 1.12f));
        fill(leaf, crown, cv::Scalar(255));
    });
    cv::Mat roof(size, CV_8U, cv::Scalar(0));
    for_items(sc.building_index, c, [&](std::size_t i) {
        const Building& b = sc.buildings[i];
        const Eigen::Vector2d lean = b.height_m * sc.style.lean_m_per_m;
        const Polygon top = translated(b.footprint, lean);
        if (lean.norm() > 0.3) fill(rgb, c.pts(sweep(b.footprint, lean)), rgb_of(b.roof_rgb, 0.55f));  // facades
        const std::vector<cv::Point> tp = c.pts(top);
        fill(rgb, tp, rgb_of(b.roof_rgb));
        fill(roof, tp, cv::Scalar(255));
        if (b.roof_style == 1) {  // gabled: the half facing away from the sun is darker
            const Eigen::Vector2d a = 0.5 * (top[0] + top[3]), e = 0.5 * (top[1] + top[2]);
            const Eigen::Vector2d side = top[0] - a;
            const bool lit = side.dot(to_sun) > 0;
            fill(rgb, c.pts(Polygon{top[0], top[1], e, a}), rgb_of(b.roof_rgb, lit ? 1.1f : 0.78f));
            cv::polylines(rgb, c.pts(Polyline{a, e}), false, rgb_of(b.roof_rgb, 1.25f), 1, cv::LINE_AA, kShift);
        } else {  // parapet and roof fixtures
            cv::polylines(rgb, tp, true, rgb_of(b.roof_rgb, 1.2f), std::max(1, static_cast<int>(c.m_to_px(0.3))),
                          cv::LINE_AA, kShift);
            Rng rng(hash_seed(static_cast<std::uint64_t>(i), {91}));
            const Eigen::Vector2d ctr = 0.25 * (top[0] + top[1] + top[2] + top[3]);
            for (int k = rng.uniform_int(0, 3); k > 0; --k) {
                const Eigen::Vector2d p =
                    ctr + 0.3 * rng.uniform(-1, 1) * (top[1] - top[0]) + 0.3 * rng.uniform(-1, 1) * (top[3] - top[0]);
                fill(
                    rgb,
                    c.pts(oriented_rect(p, (top[1] - top[0]).normalized(), rng.uniform(0.6, 2), rng.uniform(0.6, 1.5))),
                    rgb_of(b.roof_rgb, static_cast<float>(rng.uniform(0.7, 1.3))));
            }
        }
    });
    for (int y = 0; y < size.height; ++y) {
        const uchar *lf = leaf.ptr(y), *rf = roof.ptr(y), *m = c.mid.ptr(y), *f = c.fine.ptr(y);
        cv::Vec3b* out = rgb.ptr<cv::Vec3b>(y);
        for (int x = 0; x < size.width; ++x) {
            float k = 1.f;
            if (lf[x])
                k = 1.f + lf[x] * (1.f / 255) * (0.9f * (m[x] + f[x]) * (1.f / 255) - 0.85f);
            else if (rf[x])
                k = 0.84f + 0.3f * f[x] * (1.f / 255) * (0.5f + m[x] * (1.f / 255));
            if (k != 1.f)
                for (int ch = 0; ch < 3; ++ch) out[x][ch] = cv::saturate_cast<uchar>(out[x][ch] * k);
        }
    }
}

}  // namespace host::world::detail
