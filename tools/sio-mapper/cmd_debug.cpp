// `sio-mapper debug`: one picture of a region's inputs as `run` sees them - the imagery, the road centre lines,
// the footprints of the network tiles along the roads and the road mask - to check by eye that roads lie on the
// imaged roads before spending compute on a run. See docs/design/inputs-osm-tiling.md "Debug picture".
#include "commands.h"

#include "tools/pipeline/files.h"
#include "tools/pipeline/inputs.h"
#include "tools/pipeline/pipeline.h"
#include "host/osm/geojson.h"
#include "host/tiling/raster.h"
#include "host/tiling/tiles.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <vector>

namespace sio_cli {
namespace fs = std::filesystem;

namespace {

struct DebugArgs {
    std::string osm, imagery, imagery_crs = "EPSG:4326", out = "debug.png";
    bool aerial_lanes = false, north_up = false;
    std::vector<double> bbox;
    std::vector<double> view;                // the picture's area only (roads are not cut), for zooming in
    double stride_m = RunConfig{}.stride_m;  // the run's default, so the picture shows the tiles a run makes
    double margin_m = host::tiling::MaskConfig{}.margin_m;
    int max_px = 2000;
    int every = 0;  // 0: one square per tile length along a road, so squares tile the road instead of piling up
};

// RGB colours (the picture is RGB until it is encoded).
const cv::Scalar kRoad{230, 30, 30}, kMask{255, 210, 0}, kTile{0, 230, 255}, kTileUncovered{255, 60, 200},
    kNoImagery{48, 48, 48};

// The north-up picture: pixel (col, row) covers local [x0 + col g, x0 + (col+1) g] x [y1 - (row+1) g, y1 - row g].
struct Picture {
    Eigen::Vector2d top_left_local;  // (x0, y1)
    double gsd_m_per_px = 0.25;
    cv::Mat rgb;
    cv::Point2d px(const Eigen::Vector2d& p) const {
        return {(p.x() - top_left_local.x()) / gsd_m_per_px, (top_left_local.y() - p.y()) / gsd_m_per_px};
    }
    // For cv drawing with 4 fractional bits (sub-pixel lines).
    cv::Point fixed(const Eigen::Vector2d& p) const {
        const cv::Point2d q = px(p);
        return {static_cast<int>(std::lround(q.x * 16)), static_cast<int>(std::lround(q.y * 16))};
    }
};

host::osm::RoadSet load_roads(const DebugArgs& a) {
    host::osm::ReadOptions ro;
    if (!a.view.empty() && (a.view.size() != 4 || a.view[0] >= a.view[2] || a.view[1] >= a.view[3]))
        throw InputError("--view needs min_lon,min_lat,max_lon,max_lat with min < max");
    if (!a.bbox.empty()) {
        if (a.bbox.size() != 4 || a.bbox[0] >= a.bbox[2] || a.bbox[1] >= a.bbox[3])
            throw InputError("--bbox needs min_lon,min_lat,max_lon,max_lat with min < max");
        ro.bbox = host::osm::BBox{a.bbox[1], a.bbox[0], a.bbox[3], a.bbox[2]};
    }
    try {
        return host::osm::read_any_roads(a.osm, ro);
    } catch (const host::osm::Error& e) { throw InputError(e.what()); }
}

// The region: --view, else --bbox, else the roads' extent plus a quarter tile, at a gsd that keeps the longer
// side within max_px (never finer than the tiles' 0.25 m/px, which is what the network sees).
Picture make_picture(const DebugArgs& a, const host::geo::LocalFrame& frame, const host::tiling::RoadNetwork& net) {
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e300), hi = Eigen::Vector2d::Constant(-1e300);
    const std::vector<double>& box = a.view.empty() ? a.bbox : a.view;
    if (!box.empty()) {
        for (const double lat : {box[1], box[3]})
            for (const double lon : {box[0], box[2]}) {
                const Eigen::Vector2d p = frame.to_local({lat, lon});
                lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
            }
    } else {
        for (const auto& r : net.roads)
            for (const auto& p : r.points_local) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
        lo -= Eigen::Vector2d::Constant(16.0);
        hi += Eigen::Vector2d::Constant(16.0);
    }
    Picture pic;
    const double extent_m = std::max(hi.x() - lo.x(), hi.y() - lo.y());
    pic.gsd_m_per_px = std::max(0.25, extent_m / a.max_px);
    pic.top_left_local = {lo.x(), hi.y()};
    const int w = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / pic.gsd_m_per_px)));
    const int h = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / pic.gsd_m_per_px)));
    pic.rgb = cv::Mat(h, w, CV_8UC3, kNoImagery);
    return pic;
}

// The imagery where there is some (read_partial: a chip that covers part of the region still shows).
void draw_imagery(Picture& pic, host::imagery::ImagerySource& source, const host::geo::LocalFrame& frame) {
    const auto grid =
        host::imagery::OutputGrid::local_rect(frame, pic.top_left_local, pic.gsd_m_per_px, pic.rgb.cols, pic.rgb.rows);
    auto r = source.read_partial(grid);
    if (!r.image) {
        std::fprintf(stderr, "debug: no imagery over the region (%s)\n", r.reason.c_str());
        return;
    }
    if (r.valid.empty()) {
        pic.rgb = *r.image;
    } else {
        r.image->copyTo(pic.rgb, r.valid);
    }
}

// The road mask of the whole picture, drawn by the same function that masks the tiles: the picture is one big
// north-up "tile", so what is yellow here is exactly what a tile keeps.
void draw_mask(Picture& pic, const host::tiling::RoadNetwork& net, const host::tiling::MaskConfig& cfg) {
    host::geo::TileGeometry whole;
    whole.width_px = pic.rgb.cols;
    whole.height_px = pic.rgb.rows;
    whole.gsd_m_per_px = pic.gsd_m_per_px;
    whole.heading_rad = 0.0;
    whole.centre_local = pic.top_left_local + Eigen::Vector2d(0.5 * whole.width_m(), -0.5 * whole.height_m());
    const cv::Mat mask = host::tiling::render_road_mask(net, whole, cfg);
    cv::Mat tinted = pic.rgb.clone();
    tinted.setTo(kMask, mask);
    cv::addWeighted(pic.rgb, 0.65, tinted, 0.35, 0.0, pic.rgb);
    std::vector<std::vector<cv::Point>> outline;
    cv::findContours(mask, outline, cv::RETR_LIST, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(pic.rgb, outline, -1, kMask, 1, cv::LINE_8);
}

// A tile is covered when its four corners lie in the imagery's WGS84 footprint box (`run` reads the tile with
// complete coverage and skips it otherwise; the box is exact for north-up sources, a bound for rotated ones).
bool covered(const host::geo::TileGeometry& t, const host::geo::LocalFrame& frame,
             const std::optional<host::imagery::Bounds>& bounds) {
    if (!bounds) return true;
    for (const auto& [u, v] : {std::pair{0.0, 0.0},
                               {1.0 * t.width_px, 0.0},
                               {0.0, 1.0 * t.height_px},
                               {1.0 * t.width_px, 1.0 * t.height_px}})
        if (!bounds->contains(frame.to_wgs84(t.pixel_to_local(u, v)))) return false;
    return true;
}

// Tile squares (every `every`-th along a road) translucent, so dense overlaps read as density; every centre opaque.
size_t draw_tiles(Picture& pic, const std::vector<host::tiling::TileSpec>& tiles, const host::geo::LocalFrame& frame,
                  const std::optional<host::imagery::Bounds>& bounds, int every) {
    cv::Mat lines = pic.rgb.clone();
    size_t uncovered = 0, along = 0;
    std::vector<std::pair<cv::Point, bool>> centres;
    for (size_t i = 0; i < tiles.size(); ++i) {
        const auto& t = tiles[i];
        along = (i > 0 && tiles[i - 1].road == t.road) ? along + 1 : 0;
        const bool ok = covered(t.geometry, frame, bounds);
        uncovered += !ok;
        centres.emplace_back(pic.fixed(t.geometry.centre_local), ok);
        if (along % static_cast<size_t>(every) != 0) continue;
        const auto& g = t.geometry;
        const std::vector<cv::Point> square = {
            pic.fixed(g.pixel_to_local(0, 0)), pic.fixed(g.pixel_to_local(g.width_px, 0)),
            pic.fixed(g.pixel_to_local(g.width_px, g.height_px)), pic.fixed(g.pixel_to_local(0, g.height_px))};
        cv::polylines(lines, square, true, ok ? kTile : kTileUncovered, 1, cv::LINE_AA, 4);
    }
    cv::addWeighted(pic.rgb, 0.55, lines, 0.45, 0.0, pic.rgb);
    for (const auto& [c, ok] : centres)
        cv::circle(pic.rgb, c, 2 * 16, ok ? kTile : kTileUncovered, cv::FILLED, cv::LINE_AA, 4);
    return uncovered;
}

void draw_roads(Picture& pic, const host::tiling::RoadNetwork& net) {
    for (const auto& r : net.roads) {
        std::vector<cv::Point> pts;
        for (const auto& p : r.points_local) pts.push_back(pic.fixed(p));
        cv::polylines(pic.rgb, pts, false, kRoad, 2, cv::LINE_AA, 4);
    }
}

// The legend and a scale bar, on a dark box in the top-left corner.
void draw_legend(Picture& pic, const std::vector<std::pair<std::string, cv::Scalar>>& rows) {
    const double scale = 0.45;
    const int line_h = 18, pad = 6;
    int width = 0;
    for (const auto& row : rows)
        width = std::max(width, cv::getTextSize(row.first, cv::FONT_HERSHEY_SIMPLEX, scale, 1, nullptr).width);
    const int bar_m = pic.gsd_m_per_px * pic.rgb.cols > 400 ? 100 : 50;
    const int bar_px = static_cast<int>(std::lround(bar_m / pic.gsd_m_per_px));
    const cv::Rect box(0, 0, std::min(pic.rgb.cols, std::max(width, bar_px + 60) + 2 * pad),
                       std::min(pic.rgb.rows, line_h * static_cast<int>(rows.size() + 1) + 2 * pad));
    cv::Mat roi = pic.rgb(box);
    roi.convertTo(roi, -1, 0.35);  // darken in place, so the text reads on any imagery
    for (size_t i = 0; i < rows.size(); ++i)
        cv::putText(pic.rgb, rows[i].first, {pad, pad + line_h * static_cast<int>(i + 1) - 4}, cv::FONT_HERSHEY_SIMPLEX,
                    scale, rows[i].second, 1, cv::LINE_AA);
    const int y = pad + line_h * static_cast<int>(rows.size()) + 8;
    cv::line(pic.rgb, {pad, y}, {pad + bar_px, y}, {255, 255, 255}, 3);
    cv::putText(pic.rgb, std::to_string(bar_m) + " m", {pad + bar_px + 6, y + 5}, cv::FONT_HERSHEY_SIMPLEX, scale,
                {255, 255, 255}, 1, cv::LINE_AA);
}

void write_picture(const fs::path& path, const cv::Mat& rgb) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    std::vector<uint8_t> bytes;
    if (ext == ".png")
        cv::imencode(".png", bgr, bytes, {cv::IMWRITE_PNG_COMPRESSION, 9});
    else
        cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, 90});
    write_file_atomic(path, bytes.data(), bytes.size());
}

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

int run_debug(const DebugArgs& a) {
    const fs::path out(a.out);
    std::string ext = out.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg") throw InputError(a.out + ": --out must end in .png or .jpg");
    const host::osm::RoadSet roads = load_roads(a);
    // The local frame exactly as `run` makes it (the centre of the roads' WGS84 box), so tiles land where a run's do.
    double lat0 = 1e9, lat1 = -1e9, lon0 = 1e9, lon1 = -1e9;
    for (const auto& r : roads.roads)
        for (const auto& p : r.geometry)
            lat0 = std::min(lat0, p.lat_deg), lat1 = std::max(lat1, p.lat_deg), lon0 = std::min(lon0, p.lon_deg),
            lon1 = std::max(lon1, p.lon_deg);
    const host::geo::LocalFrame frame({(lat0 + lat1) / 2, (lon0 + lon1) / 2});
    const host::tiling::RoadNetwork net = host::tiling::make_road_network(roads.roads, frame, {});
    host::tiling::TilingConfig tc;
    tc.stride_m = a.stride_m;
    tc.orientation = a.north_up ? host::tiling::Orientation::kNorthUp : host::tiling::Orientation::kRoadAligned;
    const auto tiles = host::tiling::place_tiles(net, tc);
    const int every =
        a.every > 0 ? a.every : std::max(1, static_cast<int>(std::lround(tc.tile_px * tc.gsd_m_per_px / a.stride_m)));

    std::unique_ptr<host::imagery::ImagerySource> imagery;
    std::optional<host::imagery::Bounds> bounds;
    if (!a.imagery.empty()) {
        imagery = open_imagery(a.imagery, a.imagery_crs, a.aerial_lanes);
        bounds = imagery->bounds_wgs84();
        if (bounds->max_lat_deg < lat0 || bounds->min_lat_deg > lat1 || bounds->max_lon_deg < lon0 ||
            bounds->min_lon_deg > lon1)
            throw InputError(a.imagery + ": the imagery does not cover the roads of " + a.osm);
    }
    Picture pic = make_picture(a, frame, net);
    if (imagery) draw_imagery(pic, *imagery, frame);
    host::tiling::MaskConfig mc;
    mc.margin_m = a.margin_m;
    draw_mask(pic, net, mc);
    const size_t uncovered = draw_tiles(pic, tiles, frame, bounds, every);
    draw_roads(pic, net);
    double length_m = 0.0;
    for (const auto& r : net.roads) length_m += r.length_m;
    std::ostringstream tiles_row;
    tiles_row << tiles.size() << " tiles, stride " << a.stride_m << " m, "
              << (a.north_up ? "north-up" : "road-aligned");
    if (every > 1) tiles_row << " (squares of every " << every << "th)";
    if (uncovered) tiles_row << "; " << uncovered << " not covered";
    draw_legend(pic, {{fs::path(a.osm).filename().string() + ": " + std::to_string(net.roads.size()) + " roads, " +
                           fmt("%.2f km", length_m / 1000.0),
                       kRoad},
                      {"road mask (width + 2 x " + fmt("%.1f", a.margin_m) + " m)", kMask},
                      {tiles_row.str(), kTile}});
    ensure_writable_dir(out.has_parent_path() ? out.parent_path() : fs::path("."));
    write_picture(out, pic.rgb);
    std::printf(
        "roads %zu (%.2f km), tiles %zu at stride %g m (%zu not covered by the imagery), picture %dx%d at %.3f m/px: "
        "%s\n",
        net.roads.size(), length_m / 1000.0, tiles.size(), a.stride_m, uncovered, pic.rgb.cols, pic.rgb.rows,
        pic.gsd_m_per_px, a.out.c_str());
    return kOk;
}

}  // namespace

Runner add_debug(CLI::App& app, const Global&) {
    auto a = std::make_shared<DebugArgs>();
    app.add_option("--osm", a->osm,
                   "Roads: OpenStreetMap (.osm, .osm.pbf, .osm.bz2) or GeoJSON centre lines (.geojson)")
        ->required();
    app.add_option("--imagery", a->imagery,
                   "GeoTIFF, slippy-tile folder z/x/y, or an image with a world file (optional)");
    app.add_option("--imagery-crs", a->imagery_crs, "CRS of a world file (EPSG code or PROJ string)");
    app.add_flag("--aerial-lanes", a->aerial_lanes,
                 "The imagery is an aerial-lanes tile (georeferenced by *_lanes.json)");
    app.add_option("--bbox", a->bbox,
                   "Only roads inside min_lon,min_lat,max_lon,max_lat (and the picture shows that box)")
        ->delimiter(',')
        ->expected(4);
    app.add_option("--view", a->view,
                   "Picture only min_lon,min_lat,max_lon,max_lat (roads are not cut: zooming in keeps "
                   "roads that cross the edge, which --bbox drops like run --bbox)")
        ->delimiter(',')
        ->expected(4);
    app.add_option("--out", a->out, "The picture (.png or .jpg)");
    app.add_option("--stride", a->stride_m, "Metres between tile centres along a road (as run --stride)")
        ->check(CLI::Range(0.5, 64.0));
    app.add_flag("--north-up", a->north_up, "North-up tiles instead of road-aligned ones (as run --north-up)");
    app.add_option("--mask-margin", a->margin_m, "Road mask margin on each side of the carriageway, metres")
        ->check(CLI::Range(0.0, 10.0));
    app.add_option("--max-px", a->max_px, "Longest side of the picture in pixels")->check(CLI::Range(64, 8000));
    app.add_option("--every", a->every,
                   "Draw the square of every N-th tile along a road (all centres are drawn); "
                   "default: one per tile length")
        ->check(CLI::Range(1, 1000));
    return [a] { return run_debug(*a); };
}

}  // namespace sio_cli
