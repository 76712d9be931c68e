#include "host/world/render.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/hdmap/rasterize.h"
#include "host/world/render_detail.h"

namespace host::world {

using detail::TileCtx;

namespace detail {

NoiseTexture bake_noise(int size_px, int base_cells, int octaves, double persistence, double texel_m,
                        std::uint64_t seed) {
    cv::Mat acc(size_px, size_px, CV_32F, cv::Scalar(0));
    double amp = 1.0;
    for (int o = 0, cells = base_cells; o < octaves && cells <= size_px; ++o, cells *= 2, amp *= persistence) {
        Rng rng(hash_seed(seed, {static_cast<std::uint64_t>(o)}));
        std::vector<float> lattice(static_cast<std::size_t>(cells) * cells);
        for (float& v : lattice) v = static_cast<float>(rng.uniform());
        const double per = static_cast<double>(size_px) / cells;
        for (int y = 0; y < size_px; ++y) {
            const double fy = y / per;
            const int y0 = static_cast<int>(fy) % cells, y1 = (y0 + 1) % cells;
            double ty = fy - std::floor(fy);
            ty = ty * ty * (3 - 2 * ty);  // smoothstep: no grid-aligned creases
            float* row = acc.ptr<float>(y);
            for (int x = 0; x < size_px; ++x) {
                const double fx = x / per;
                const int x0 = static_cast<int>(fx) % cells, x1 = (x0 + 1) % cells;
                double tx = fx - std::floor(fx);
                tx = tx * tx * (3 - 2 * tx);
                const auto at = [&](int yy, int xx) { return lattice[static_cast<std::size_t>(yy) * cells + xx]; };
                const double v = (1 - ty) * ((1 - tx) * at(y0, x0) + tx * at(y0, x1)) +
                                 ty * ((1 - tx) * at(y1, x0) + tx * at(y1, x1));
                row[x] += static_cast<float>(amp * v);
            }
        }
    }
    double mn = 0, mx = 1;
    cv::minMaxLoc(acc, &mn, &mx);
    NoiseTexture t;
    acc.convertTo(t.texels, CV_8U, 255.0 / std::max(1e-9, mx - mn), -mn * 255.0 / std::max(1e-9, mx - mn));
    t.texel_m = texel_m;
    cv::repeat(t.texels, 6, 6, t.tiled);
    return t;
}

void fill(cv::Mat& img, const std::vector<cv::Point>& pts, const cv::Scalar& colour) {
    if (pts.size() < 3) return;
    const cv::Point* p = pts.data();
    const int n = static_cast<int>(pts.size());
    cv::fillPoly(img, &p, &n, 1, colour, cv::LINE_AA, kShift);
}

Eigen::Vector2d shadow_per_m(const Style& st) {
    const double len = 1.0 / std::tan(st.sun_elevation_rad);
    return {-len * std::cos(st.sun_azimuth_rad), -len * std::sin(st.sun_azimuth_rad)};
}

}  // namespace detail

struct AerialRenderer::Textures {
    detail::NoiseTexture fine, mid, low;
};

AerialRenderer::AerialRenderer(const Scene& scene, std::uint64_t texture_seed) : scene_(scene) {
    auto t = std::make_unique<Textures>();
    // Asphalt grain (0.1-0.4 m), patchiness and foliage (0.8-13 m), illumination and wear (30-250 m).
    t->fine = detail::bake_noise(512, 128, 3, 0.6, 0.1, hash_seed(texture_seed, {1}));
    t->mid = detail::bake_noise(512, 16, 5, 0.55, 0.4, hash_seed(texture_seed, {2}));
    t->low = detail::bake_noise(256, 4, 4, 0.5, 4.0, hash_seed(texture_seed, {3}));
    textures_ = std::move(t);
}

AerialRenderer::~AerialRenderer() = default;

TileVariation random_variation(std::uint64_t seed, const VariationRanges& r) {
    Rng rng(hash_seed(seed, {77}));
    TileVariation v;
    const double g = 1 + rng.uniform(-r.gain, r.gain);
    for (int k = 0; k < 3; ++k)
        v.gain_rgb[k] = static_cast<float>(g * (1 + rng.uniform(-r.channel_gain, r.channel_gain)));
    v.gamma = 1 + rng.uniform(-r.gamma, r.gamma);
    v.haze = rng.uniform(0, r.haze_max);
    v.blur_sigma_px = rng.uniform(0, r.blur_max_px);
    v.noise_sigma = rng.uniform(r.noise_min, r.noise_max);
    v.jpeg_quality = rng.chance(r.jpeg_prob) ? rng.uniform_int(r.jpeg_min, r.jpeg_max) : 0;
    v.shift_px = {rng.uniform(-r.shift_max_px, r.shift_max_px), rng.uniform(-r.shift_max_px, r.shift_max_px)};
    return v;
}

namespace {

// Samples a periodic texture on the tile's pixels (bilinear, wrapped): texel = local metres / texel_m.
void sample(const detail::NoiseTexture& t, const geo::TileGeometry& g, cv::Mat& out) {
    const double c = std::cos(g.heading_rad), s = std::sin(g.heading_rad), k = g.gsd_m_per_px / t.texel_m;
    // pixel (col, row) -> local: centre + du (c, s) + dv (-s, c), du = (col + 0.5 - W/2) gsd, dv = (H/2 - row - 0.5) gsd.
    const double ox = g.centre_local.x() / t.texel_m, oy = -g.centre_local.y() / t.texel_m;
    const double u0 = 0.5 - 0.5 * g.width_px, v0 = 0.5 * g.height_px - 0.5;
    cv::Matx23d m(k * c, k * s, 0, -k * s, k * c, 0);  // texel (x, -y) per pixel step
    m(0, 2) = ox + k * (c * u0 - s * v0);
    m(1, 2) = oy - k * (s * u0 + c * v0);
    const double period = t.texels.cols;
    auto wrap = [&](double v) { return std::fmod(std::fmod(v, period) + period, period); };
    // The tile reaches at most this far (texels) from its corner in any direction.
    const double reach = k * std::max(g.width_px, g.height_px) * 1.415 + 2.0;
    const double base = std::ceil(reach / period) * period;
    if (base + reach + period <= t.tiled.cols) {  // inside the repeated copy: plain bilinear sampling
        m(0, 2) = wrap(m(0, 2)) + base;
        m(1, 2) = wrap(m(1, 2)) + base;
        cv::warpAffine(t.tiled, out, m, cv::Size(g.width_px, g.height_px), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                       cv::BORDER_REPLICATE);
        return;
    }
    m(0, 2) = wrap(m(0, 2)) + period;  // large tiles: wrapped borders (slower), small fixed-point coordinates
    m(1, 2) = wrap(m(1, 2)) + period;
    cv::warpAffine(t.texels, out, m, cv::Size(g.width_px, g.height_px), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_WRAP);
}

template <class F>
void for_items(const BoxGrid& grid, const TileCtx& c, F&& fn) {
    thread_local std::vector<int> ids;
    grid.query(c.lo, c.hi, ids);
    for (int i : ids) fn(static_cast<std::size_t>(i));
}

void draw_stroke(cv::Mat& img, const TileCtx& c, const PaintStroke& st, double value, int pad = 0, double extra_m = 0) {
    const std::vector<cv::Point> pts = c.pts(st.points, pad);
    const double w_px = c.m_to_px(st.width_m + extra_m);
    // Paint thinner than a pixel still shows as a faint, mixed pixel: coverage scales with the width.
    const int thick = std::max(1, static_cast<int>(std::lround(w_px)));
    const double cover = w_px < 1.5 ? std::min(1.0, 0.5 + w_px) : 1.0;
    cv::polylines(img, pts, false, cv::Scalar(value * cover), thick, cv::LINE_AA, detail::kShift);
}

// Road surface, sidewalk and kerb coverage on the padded canvas, cropped to the tile.
void surface_layers(const Scene& sc, const TileCtx& c, cv::Mat& road, cv::Mat& walk, cv::Mat& kerb) {
    const int W = c.g.width_px + 2 * c.pad, H = c.g.height_px + 2 * c.pad;
    cv::Mat canvas(H, W, CV_8U, cv::Scalar(0));
    for_items(sc.road_index, c,
              [&](std::size_t i) { detail::fill(canvas, c.pts(sc.road_polygons[i], c.pad), cv::Scalar(255)); });
    for_items(sc.stroke_index, c, [&](std::size_t i) { draw_stroke(canvas, c, sc.road_strokes[i], 255, c.pad); });
    // Slivers between lane polygons that do not share their boundaries (SceneConfig::surface_gap_close_m): a
    // closing with a disc of that diameter, odd in pixels (0, or under 3 px: none). The canvas is padded, so the
    // tile's edge is not one.
    const int close_px = static_cast<int>(std::lround(c.m_to_px(sc.surface_gap_close_m))) | 1;
    if (close_px >= 3)
        cv::morphologyEx(canvas, canvas, cv::MORPH_CLOSE,
                         cv::getStructuringElement(cv::MORPH_ELLIPSE, {close_px, close_px}));
    // Distance from the road (px) on the canvas: sidewalks and kerbs are bands around the whole surface.
    cv::Mat off;
    cv::threshold(canvas, off, 127, 255, cv::THRESH_BINARY_INV);
    cv::Mat dist;
    cv::distanceTransform(off, dist, cv::DIST_L2, 3);
    const cv::Rect roi(c.pad, c.pad, c.g.width_px, c.g.height_px);
    road = canvas(roi).clone();
    const float walk_px = static_cast<float>(c.m_to_px(sc.style.sidewalk_width_m));
    const float kerb_px = static_cast<float>(std::max(1.0, c.m_to_px(sc.style.kerb_width_m)));
    walk.create(road.size(), CV_8U);
    kerb.create(road.size(), CV_8U);
    for (int y = 0; y < road.rows; ++y) {
        const float* d = dist.ptr<float>(y + c.pad) + c.pad;
        uchar* w = walk.ptr<uchar>(y);
        uchar* k = kerb.ptr<uchar>(y);
        for (int x = 0; x < road.cols; ++x) {
            w[x] = static_cast<uchar>(std::clamp((walk_px + 0.5f - d[x]) * 255.f, 0.f, 255.f));
            k[x] = static_cast<uchar>(std::clamp((kerb_px + 0.5f - d[x]) * 255.f, 0.f, 255.f));
        }
    }
}

}  // namespace

void AerialRenderer::render(const geo::TileGeometry& tile, const TileVariation& var, cv::Mat& rgb,
                            RenderLayers* layers) const {
    const Scene& sc = scene_;
    const Style& st = sc.style;
    TileCtx c;
    c.g = tile;
    if (var.shift_px.squaredNorm() > 0)
        c.g.centre_local =
            tile.pixel_to_local(0.5 * tile.width_px + var.shift_px.x(), 0.5 * tile.height_px + var.shift_px.y());
    c.pad = static_cast<int>(std::ceil(c.m_to_px(st.sidewalk_width_m + st.kerb_width_m))) + 2;
    hdmap::tile_bounds_local(c.g, c.pad + 2, c.lo, c.hi);
    sample(textures_->fine, c.g, c.fine);
    sample(textures_->mid, c.g, c.mid);
    sample(textures_->low, c.g, c.low);

    cv::Mat road, walk, kerb;
    surface_layers(sc, c, road, walk, kerb);
    const cv::Size size(c.g.width_px, c.g.height_px);
    cv::Mat patch(size, CV_8U, cv::Scalar(128)), dark(size, CV_8U, cv::Scalar(0));
    cv::Mat white(size, CV_8U, cv::Scalar(0)), yellow(size, CV_8U, cv::Scalar(0));
    for_items(sc.patch_index, c, [&](std::size_t i) {
        detail::fill(patch, c.pts(sc.patches[i].points),
                     cv::Scalar(std::clamp(128.0 * sc.patches[i].gain, 0.0, 255.0)));
    });
    for_items(sc.track_index, c,
              [&](std::size_t i) { draw_stroke(dark, c, sc.wheel_tracks[i], 255 * sc.wheel_tracks[i].strength); });
    for_items(sc.crack_index, c, [&](std::size_t i) {
        cv::polylines(dark, c.pts(sc.cracks[i]), false, cv::Scalar(80), 1, cv::LINE_AA, detail::kShift);
    });
    for_items(sc.paint_index, c, [&](std::size_t i) {
        const PaintStroke& p = sc.lane_paint[i];
        draw_stroke(p.yellow ? yellow : white, c, p, 255 * p.strength);
    });
    cv::Mat distract;
    if (layers) distract = cv::Mat::zeros(size, CV_8U);
    for_items(sc.distractor_index, c, [&](std::size_t i) {
        const PaintPolygon& p = sc.distractors[i];
        detail::fill(p.yellow ? yellow : white, c.pts(p.points), cv::Scalar(255 * p.strength));
        if (layers) detail::fill(distract, c.pts(p.points), cv::Scalar(255));
    });
    if (layers) {
        layers->road = road.clone();
        layers->distractor_paint = distract;
        layers->lane_paint = cv::Mat::zeros(size, CV_8U);
        for_items(sc.paint_index, c, [&](std::size_t i) { draw_stroke(layers->lane_paint, c, sc.lane_paint[i], 255); });
    }

    // Composition of the ground layers, per pixel.
    rgb.create(size, CV_8UC3);
    const float grass_cut = static_cast<float>(1.0 - st.grass_share);
    for (int y = 0; y < size.height; ++y) {
        const uchar *f = c.fine.ptr(y), *m = c.mid.ptr(y), *l = c.low.ptr(y), *r = road.ptr(y), *wk = walk.ptr(y),
                    *kb = kerb.ptr(y), *pa = patch.ptr(y), *dk = dark.ptr(y), *wh = white.ptr(y), *ye = yellow.ptr(y);
        cv::Vec3b* out = rgb.ptr<cv::Vec3b>(y);
        for (int x = 0; x < size.width; ++x) {
            const float fn = f[x] * (1.f / 255), mn = m[x] * (1.f / 255), ln = l[x] * (1.f / 255);
            // Open ground: grass or bare soil by a large-scale field, with mottling.
            const float gmix = std::clamp((0.6f * ln + 0.4f * mn - grass_cut) * 6.f + 0.5f, 0.f, 1.f);
            Eigen::Vector3f col = (gmix * st.grass + (1 - gmix) * st.soil) * (0.66f + 0.4f * mn + 0.26f * fn);
            const Eigen::Vector3f walk_col = st.sidewalk * (0.9f + 0.12f * fn + 0.06f * mn);
            col += (wk[x] * (1.f / 255)) * (walk_col - col);
            col += (kb[x] * (1.f / 255)) * (st.kerb * (0.95f + 0.1f * fn) - col);
            // Asphalt: old and new surface by the mid-scale field, aggregate grain, patches, tracks and cracks.
            const float age = std::clamp((mn - 0.35f) * 2.5f, 0.f, 1.f);
            Eigen::Vector3f asph = (st.asphalt + age * (st.asphalt_old - st.asphalt)) * (0.86f + 0.28f * fn);
            asph *= (pa[x] * (1.f / 128)) * (1.f - 0.5f * dk[x] * (1.f / 255));
            col += (r[x] * (1.f / 255)) * (asph - col);
            // Paint wears off in patches: the mid-scale field gates it, the grain breaks its edges.
            const float wear = std::clamp((0.6f * mn + 0.4f * fn - 0.15f) * 4.f, 0.f, 1.f);
            col += (wh[x] * (1.f / 255) * wear) * (st.white * (0.92f + 0.1f * fn) - col);
            col += (ye[x] * (1.f / 255) * wear) * (st.yellow * (0.92f + 0.1f * fn) - col);
            out[x] = cv::Vec3b(cv::saturate_cast<uchar>(col.x()), cv::saturate_cast<uchar>(col.y()),
                               cv::saturate_cast<uchar>(col.z()));
        }
    }

    detail::draw_vehicles(sc, c, rgb);
    cv::Mat shadow(size, CV_8U, cv::Scalar(0));
    detail::draw_shadows(sc, c, shadow);
    cv::GaussianBlur(shadow, shadow, cv::Size(3, 3), 0.8);
    const float dark_k = static_cast<float>(st.shadow_darkness) / 255.f;
    for (int y = 0; y < size.height; ++y) {
        const uchar* s = shadow.ptr(y);
        cv::Vec3b* out = rgb.ptr<cv::Vec3b>(y);
        for (int x = 0; x < size.width; ++x) {
            if (!s[x]) continue;
            // Shadows are lit by the blue sky only: darker in red than in blue.
            const float k = dark_k * s[x];
            out[x] = cv::Vec3b(cv::saturate_cast<uchar>(out[x][0] * (1 - 1.08f * k)),
                               cv::saturate_cast<uchar>(out[x][1] * (1 - k)),
                               cv::saturate_cast<uchar>(out[x][2] * (1 - 0.85f * k)));
        }
    }
    detail::draw_above(sc, c, rgb);

    // Imaging: illumination over the region, exposure and colour, haze, optics, sensor noise, compression.
    std::array<std::array<uchar, 256>, 3> lut{};
    for (int k = 0; k < 3; ++k)
        for (int v = 0; v < 256; ++v)
            lut[static_cast<std::size_t>(k)][static_cast<std::size_t>(v)] = cv::saturate_cast<uchar>(
                255.0 * std::pow(std::clamp(v * var.gain_rgb[k] / 255.0, 0.0, 1.0), var.gamma) *
                    (1 - var.haze / 255.0) +
                var.haze);
    for (int y = 0; y < size.height; ++y) {
        const uchar* l = c.low.ptr(y);
        cv::Vec3b* out = rgb.ptr<cv::Vec3b>(y);
        for (int x = 0; x < size.width; ++x) {
            const float illum = 0.9f + 0.2f * l[x] * (1.f / 255);
            for (int k = 0; k < 3; ++k)
                out[x][k] = lut[static_cast<std::size_t>(k)][cv::saturate_cast<uchar>(out[x][k] * illum)];
        }
    }
    if (var.blur_sigma_px > 0.05) cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), var.blur_sigma_px);
    if (var.noise_sigma > 0) {
        cv::Mat noise(size, CV_16SC3);
        cv::RNG rng(hash_seed(static_cast<std::uint64_t>(std::llround(c.g.centre_local.x() * 100)),
                              {static_cast<std::uint64_t>(std::llround(c.g.centre_local.y() * 100)),
                               static_cast<std::uint64_t>(var.noise_sigma * 1000)}));
        rng.fill(noise, cv::RNG::NORMAL, 0, var.noise_sigma);
        cv::add(rgb, noise, rgb, cv::noArray(), CV_8UC3);
    }
    if (var.jpeg_quality > 0) {
        std::vector<uchar> buf;
        cv::Mat bgr;
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
        cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, var.jpeg_quality});
        cv::cvtColor(cv::imdecode(buf, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
    }
}

cv::Mat AerialRenderer::render(const geo::TileGeometry& tile, const TileVariation& variation) const {
    cv::Mat rgb;
    render(tile, variation, rgb);
    return rgb;
}

}  // namespace host::world
