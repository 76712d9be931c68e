#include "viewer.h"

#include "files.h"
#include "report.h"
#include "viewer_assets.h"

#include "host/geo/geo.h"
#include "host/lanelet/lanelet.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The polyline with the vertices Douglas-Peucker keeps at tolerance_m: a surveyed truth has a vertex every metre
// on straight roads, which the browser would project at every zoom for nothing.
std::vector<Eigen::Vector2d> simplified(const std::vector<Eigen::Vector2d>& pts, double tolerance_m) {
    if (pts.size() < 3) return pts;
    std::vector<char> keep(pts.size(), 0);
    keep.front() = keep.back() = 1;
    std::vector<std::pair<size_t, size_t>> todo{{0, pts.size() - 1}};
    while (!todo.empty()) {
        const auto [a, b] = todo.back();
        todo.pop_back();
        const Eigen::Vector2d d = pts[b] - pts[a];
        const double len = d.norm();
        double worst = -1;
        size_t at = a;
        for (size_t i = a + 1; i < b; ++i) {
            const Eigen::Vector2d v = pts[i] - pts[a];
            const double dist = len > 1e-12 ? std::abs(d.x() * v.y() - d.y() * v.x()) / len : v.norm();
            if (dist > worst) worst = dist, at = i;
        }
        if (worst > tolerance_m) {
            keep[at] = 1;
            todo.push_back({a, at});
            todo.push_back({at, b});
        }
    }
    std::vector<Eigen::Vector2d> out;
    for (size_t i = 0; i < pts.size(); ++i)
        if (keep[i]) out.push_back(pts[i]);
    return out;
}

// How far a drawn vertex may move: a tenth of the finest base-layer pixel (0.25 m), invisible at any zoom.
constexpr double kDrawTolerance_m = 0.025;

// One layer of data.js: features of {"c": [lat, lon, dlat, dlon, ...], "p": {properties}} written by hand (a
// city's map has 10^5 points; a json tree of them would be slow and big): integers of 1e-7 deg (~1 cm, like
// map.geojson), the first point's and then each point's step from the one before, which halves the file (the
// browser's parse time) and adds no rounding: the sums are the rounded coordinates exactly.
class LayerWriter {
public:
    LayerWriter(std::string& out, const host::geo::LocalFrame& frame) : out_(out), frame_(frame) {}
    void feature(const std::vector<Eigen::Vector2d>& line_local, const json& props, bool simplify = true) {
        const std::vector<Eigen::Vector2d> points_local =
            simplify ? simplified(line_local, kDrawTolerance_m) : line_local;
        out_ += count_++ ? ",\n{\"c\":[" : "\n{\"c\":[";
        char buf[64];
        long long lat_prev = 0, lon_prev = 0;
        for (size_t i = 0; i < points_local.size(); ++i) {
            const host::geo::LatLon ll = frame_.to_wgs84(points_local[i]);
            const long long lat = std::llround(ll.lat_deg * 1e7), lon = std::llround(ll.lon_deg * 1e7);
            std::snprintf(buf, sizeof buf, "%s%lld,%lld", i ? "," : "", lat - lat_prev, lon - lon_prev);
            lat_prev = lat, lon_prev = lon;
            out_ += buf;
        }
        out_ += "],\"p\":";
        out_ += props.dump();
        out_ += '}';
    }
    size_t count() const { return count_; }

private:
    std::string& out_;
    const host::geo::LocalFrame& frame_;
    size_t count_ = 0;
};

double rounded(double v, double step) { return std::round(v / step) * step; }

void lines_layer(LayerWriter& w, const host::hdmap::Map& m, bool lane_lines_only) {
    for (const auto& b : m.boundaries) {
        if (b.points_local.size() < 2 || (lane_lines_only && !b.lane_class())) continue;
        const auto cls = b.lane_class();
        w.feature(b.points_local, {{"type", std::string(host::hdmap::to_string(b.type))},
                                   {"class", cls ? json(static_cast<int>(*cls)) : json(nullptr)},
                                   {"confidence", rounded(b.confidence, 1e-3)},
                                   {"road_id", b.road_id},
                                   {"length_m", rounded(b.length_m(), 0.01)},
                                   {"source_id", b.source_id}});
    }
}

// The lanelets' centre lines, as lanes.geojson has them (host::lanelet::lane_graph_geojson).
void lanelets_layer(LayerWriter& w, const host::hdmap::Map& m) {
    std::vector<std::vector<int>> preds(m.lanes.size());
    for (size_t l = 0; l < m.lanes.size(); ++l)
        for (int s : m.lanes[l].successors)
            if (s >= 0 && size_t(s) < m.lanes.size()) preds[size_t(s)].push_back(static_cast<int>(l));
    for (size_t l = 0; l < m.lanes.size(); ++l) {
        const auto& lane = m.lanes[l];
        const auto centre = host::lanelet::lane_centerline(m, lane);
        if (centre.size() < 2) continue;
        w.feature(centre, {{"id", l},
                           {"source_id", lane.source_id},
                           {"road_id", lane.road_id},
                           {"successors", lane.successors},
                           {"predecessors", preds[l]},
                           {"is_intersection", lane.is_intersection},
                           {"length_m", rounded(host::hdmap::polyline_length_m(centre), 0.01)}});
    }
}

// The edges the matching left unmatched, one feature per edge (so the layer's count is metrics.json's
// constructed_edges - matched, or ground_truth_edges - matched).
void unmatched_layer(LayerWriter& w, const host::eval::EdgeMatching& m, bool ground_truth) {
    const auto& edges = ground_truth ? m.ground_truth : m.constructed;
    std::vector<char> matched(edges.size(), 0);
    for (const auto& e : m.matches) matched[size_t(ground_truth ? e.ground_truth : e.constructed)] = 1;
    for (size_t i = 0; i < edges.size(); ++i) {
        if (matched[i]) continue;
        const auto& e = edges[i];
        w.feature({e.start_local, e.end_local}, {{"edge", i},
                                                 {"class", std::string(host::eval::lane_class_name(e.lane_class))},
                                                 {"length_m", rounded((e.end_local - e.start_local).norm(), 0.01)}});
    }
}

void roads_layer(LayerWriter& w, const Region& r) {
    for (const auto& road : r.net.roads)
        if (road.points_local.size() >= 2)
            w.feature(road.points_local, {{"way_id", road.way_id},
                                          {"width_m", rounded(road.width_m, 0.01)},
                                          {"length_m", rounded(road.length_m, 0.01)}});
}

void tiles_layer(LayerWriter& w, const Region& r) {
    for (size_t i = 0; i < r.tiles.size(); ++i) {
        const auto& g = r.tiles[i].geometry;
        const double W = g.width_px, H = g.height_px;
        w.feature(
            {g.pixel_to_local(0, 0), g.pixel_to_local(W, 0), g.pixel_to_local(W, H), g.pixel_to_local(0, H)},
            {{"tile", i}, {"way_id", r.net.roads[r.tiles[i].road].way_id}, {"s_m", rounded(r.tiles[i].s_m, 0.01)}},
            false);
    }
}

struct TileRange {
    int zoom = 0, x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // inclusive
    long count() const { return long(x1 - x0 + 1) * (y1 - y0 + 1); }
};

TileRange tile_range(const host::imagery::Bounds& b, int zoom) {
    namespace wm = host::geo::web_mercator;
    const Eigen::Vector2d nw = wm::to_pixel({b.max_lat_deg, b.min_lon_deg}, zoom) / 256.0;
    const Eigen::Vector2d se = wm::to_pixel({b.min_lat_deg, b.max_lon_deg}, zoom) / 256.0;
    return {zoom, int(std::floor(nw.x())), int(std::floor(nw.y())), int(std::floor(se.x())), int(std::floor(se.y()))};
}

// The base layer: the imagery inside box resampled once into Web Mercator tiles, from the finest zoom that keeps
// within kViewerMaxTilesPerZoom (and no finer than gsd_m) down to one tile or five zooms less. Tiles without
// imagery are not written; the page asks only for those listed.
json write_base_tiles(const fs::path& dir, host::imagery::ImagerySource& imagery, const host::imagery::Bounds& box,
                      double gsd_m) {
    const double lat = 0.5 * (box.min_lat_deg + box.max_lat_deg);
    int max_zoom = std::min(22, host::geo::web_mercator::zoom_for_gsd(lat, gsd_m));
    while (max_zoom > 0 && tile_range(box, max_zoom).count() > kViewerMaxTilesPerZoom) --max_zoom;
    int min_zoom = max_zoom;
    while (min_zoom > 0 && max_zoom - min_zoom < 5 && tile_range(box, min_zoom).count() > 1) --min_zoom;
    json tiles = json::array();
    for (int z = min_zoom; z <= max_zoom; ++z) {
        const TileRange r = tile_range(box, z);
        for (int x = r.x0; x <= r.x1; ++x)
            for (int y = r.y0; y <= r.y1; ++y) {
                const auto img = read_imagery_rgb(imagery, host::imagery::OutputGrid::web_mercator_tile(z, x, y));
                if (!img) continue;
                const std::string key = std::to_string(z) + "/" + std::to_string(x) + "/" + std::to_string(y);
                fs::create_directories(dir / "viewer" / "tiles" / std::to_string(z) / std::to_string(x));
                write_image_atomic(dir / "viewer" / "tiles" / (key + ".jpg"), *img);
                tiles.push_back(key);
            }
    }
    if (tiles.empty()) return nullptr;
    return {{"min_zoom", min_zoom}, {"max_zoom", max_zoom}, {"tiles", tiles}};
}

// The WGS84 box around this run's tile footprints: the region's for a run, the shard's strip for a shard (so a
// shard resamples only its own imagery), and around every line the mapper can draw.
host::imagery::Bounds tiles_box(const Region& r) {
    host::imagery::Bounds b{90, 180, -90, -180};
    for (const auto& t : r.tiles) {
        const auto& g = t.geometry;
        for (const auto& corner : {g.pixel_to_local(0, 0), g.pixel_to_local(g.width_px, 0),
                                   g.pixel_to_local(0, g.height_px), g.pixel_to_local(g.width_px, g.height_px)}) {
            const host::geo::LatLon ll = r.frame.to_wgs84(corner);
            b.min_lat_deg = std::min(b.min_lat_deg, ll.lat_deg), b.max_lat_deg = std::max(b.max_lat_deg, ll.lat_deg);
            b.min_lon_deg = std::min(b.min_lon_deg, ll.lon_deg), b.max_lon_deg = std::max(b.max_lon_deg, ll.lon_deg);
        }
    }
    if (r.tiles.empty()) return {r.min_lat_deg, r.min_lon_deg, r.max_lat_deg, r.max_lon_deg};
    return b;
}

host::imagery::Bounds intersection(const host::imagery::Bounds& a, const host::imagery::Bounds& b) {
    return {std::max(a.min_lat_deg, b.min_lat_deg), std::max(a.min_lon_deg, b.min_lon_deg),
            std::min(a.max_lat_deg, b.max_lat_deg), std::min(a.max_lon_deg, b.max_lon_deg)};
}

json summary_json(const ViewerInputs& in) {
    const RunResult& r = *in.result;
    return {{"roads", r.roads},
            {"tiles", r.tiles},
            {"tiles_without_imagery", r.tiles_without_imagery},
            {"lanes", r.lanes},
            {"lane_length_m", rounded(r.lane_length_m, 0.1)},
            {"lanelets", r.lanelets},
            {"lane_source", in.lane_source}};
}

// data.js: `window.SIO_VIEWER_DATA = {...};`, the layers written feature by feature.
std::string data_js(const ViewerInputs& in, const host::imagery::Bounds& box, const json& base,
                    const std::string& base_note) {
    const Region& region = *in.region;
    json head = {{"summary", summary_json(in)},
                 {"bounds", {{box.min_lat_deg, box.min_lon_deg}, {box.max_lat_deg, box.max_lon_deg}}},
                 {"base", base},
                 {"base_note", base_note},
                 {"metrics", in.metrics},
                 {"am_curve", in.metrics.is_null() ? json(nullptr) : json("am_curve.png")}};
    std::string out =
        "// Written by sio-mapper: the data of index.html (a script, since a file:// page may not fetch JSON).\n";
    out += "window.SIO_VIEWER_DATA = ";
    std::string h = head.dump();
    h.pop_back();  // the closing brace: the layers follow
    out += h;
    out += ",\"layers\":{";
    auto layer = [&](const char* name, auto&& fill) {
        out += out.back() == '{' ? "\"" : ",\n\"";
        out += name;
        out += "\":[";
        LayerWriter w(out, region.frame);
        fill(w);
        out += "]";
    };
    layer("lines", [&](LayerWriter& w) { lines_layer(w, *in.map, false); });
    if (in.lanelets) layer("lanelets", [&](LayerWriter& w) { lanelets_layer(w, *in.lanelets); });
    if (in.ground_truth) layer("truth", [&](LayerWriter& w) { lines_layer(w, *in.ground_truth, true); });
    if (in.matching) {
        layer("unmatched_map", [&](LayerWriter& w) { unmatched_layer(w, *in.matching, false); });
        layer("unmatched_truth", [&](LayerWriter& w) { unmatched_layer(w, *in.matching, true); });
    }
    layer("roads", [&](LayerWriter& w) { roads_layer(w, region); });
    layer("tiles", [&](LayerWriter& w) { tiles_layer(w, region); });
    out += "}};\n";
    return out;
}

}  // namespace

void write_viewer(const fs::path& dir, const ViewerInputs& in) {
    for (size_t i = 0; i < viewer_assets::kNumAssets; ++i) {
        const auto& a = viewer_assets::kAssets[i];
        if (std::string_view(a.name) == "index.html") continue;  // last: the page appears when its files are there
        fs::create_directories((dir / a.name).parent_path());
        write_file_atomic(dir / a.name, a.data, a.size);
    }
    const host::imagery::Bounds box = tiles_box(*in.region);
    json base = nullptr;
    std::string note;
    if (!viewer_assets::kHaveLeaflet) {
        note = "sio-mapper was built without libjs-leaflet (tools/setup-debian.sh installs it): no map can be shown";
    } else if (!in.imagery) {
        note = "This run has no imagery (--oracle without --imagery): no base layer.";
    } else {
        const double gsd_m = in.region->tiles.empty() ? 0.25 : in.region->tiles.front().geometry.gsd_m_per_px;
        const host::imagery::Bounds b = intersection(box, in.imagery->bounds_wgs84());
        if (b.min_lat_deg < b.max_lat_deg && b.min_lon_deg < b.max_lon_deg)
            base = write_base_tiles(dir, *in.imagery, b, gsd_m);
        if (base.is_null()) note = "The imagery covers none of the run's tiles: no base layer.";
    }
    write_file_atomic(dir / "viewer" / "data.js", data_js(in, box, base, note));
    for (size_t i = 0; i < viewer_assets::kNumAssets; ++i)
        if (std::string_view(viewer_assets::kAssets[i].name) == "index.html")
            write_file_atomic(dir / "index.html", viewer_assets::kAssets[i].data, viewer_assets::kAssets[i].size);
}

}  // namespace pipeline
