#include "host/world/dataset.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "host/hdmap/aerial_lanes.h"
#include "host/hdmap/rasterize.h"
#include "host/tiling/tiles.h"
#include "host/world/lane_roads.h"

namespace host::world {

namespace fs = std::filesystem;

DatasetSource source_from_map(const std::string& name, hdmap::Map map) {
    DatasetSource s;
    s.name = name;
    s.roads = roads_from_lane_graph(lane_graph_of(map));
    if (s.roads.empty()) throw Error("dataset: map '" + name + "' gives no roads (no lanes with centre lines?)");
    s.map = std::move(map);
    return s;
}

DatasetSource source_from_aerial_lanes(const std::string& name, const std::string& lanes_json_path, double gsd,
                                       const hdmap::BoundaryDerivation& derivation, bool ignore_outer_edges,
                                       std::uint8_t unscored_classes) {
    const hdmap::AerialLanesTile tile = hdmap::read_aerial_lanes(lanes_json_path);
    // sat_N_lanes.json sits beside sat_N.jpg.
    std::string image_path = lanes_json_path;
    const std::size_t cut = image_path.rfind("_lanes.json");
    if (cut == std::string::npos) throw Error(lanes_json_path + ": expected a file named <tile>_lanes.json");
    image_path = image_path.substr(0, cut) + ".jpg";
    const cv::Mat bgr = cv::imread(image_path, cv::IMREAD_COLOR);
    if (bgr.empty()) throw Error(image_path + ": cannot read the aerial image");
    if (bgr.cols != tile.width_px || bgr.rows != tile.height_px)
        throw Error(image_path + ": image is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", " +
                    lanes_json_path + " says " + std::to_string(tile.width_px) + "x" + std::to_string(tile.height_px));
    hdmap::BoundaryDerivation labels = derivation;
    if (ignore_outer_edges) labels.outer_edges = false;
    DatasetSource s = source_from_map(name, hdmap::aerial_lanes_map(tile, labels));
    if (ignore_outer_edges) {
        hdmap::BoundaryDerivation edges = derivation;
        edges.only_outer_edges = true;
        s.ignore_map = hdmap::aerial_lanes_map(tile, edges);
    }
    s.unscored_classes = unscored_classes;
    // Resample once to the dataset's GSD (area averaging, corner-aligned: continuous coordinates scale by f).
    const double f = tile.m_per_px / gsd;
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(), f, f, f < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::cvtColor(small, s.image, cv::COLOR_BGR2RGB);
    // Local metres (x east, y north, from the tile centre) -> source pixel (col, row) = (W/2 + x/mpp, H/2 - y/mpp).
    const double k = f / tile.m_per_px;
    s.local_to_image << k, 0, 0.5 * tile.width_px * f, 0, -k, 0.5 * tile.height_px * f;
    return s;
}

namespace {

// A tile cut from real imagery: dst pixel centre (i + 0.5, j + 0.5) -> local -> source continuous -> index - 0.5.
// Returns the RGB tile and the mask of pixels that lie inside the image.
void cut_aerial(const DatasetSource& src, const geo::TileGeometry& g, cv::Mat& rgb, cv::Mat& inside) {
    cv::Mat m(2, 3, CV_64F);
    const auto to_src = [&](double u, double v) {
        const Eigen::Vector2d l = g.pixel_to_local(u + 0.5, v + 0.5);
        return Eigen::Vector2d(src.local_to_image.leftCols<2>() * l + src.local_to_image.col(2) -
                               Eigen::Vector2d(0.5, 0.5));
    };
    const Eigen::Vector2d o = to_src(0, 0);
    const Eigen::Vector2d du = to_src(1, 0) - o, dv = to_src(0, 1) - o;
    m.at<double>(0, 0) = du.x(), m.at<double>(0, 1) = dv.x(), m.at<double>(0, 2) = o.x();
    m.at<double>(1, 0) = du.y(), m.at<double>(1, 1) = dv.y(), m.at<double>(1, 2) = o.y();
    const cv::Size size(g.width_px, g.height_px);
    cv::warpAffine(src.image, rgb, m, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                   cv::Scalar::all(0));
    const cv::Mat ones(src.image.size(), CV_8U, cv::Scalar(255));
    cv::warpAffine(ones, inside, m, size, cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, cv::Scalar(0));
}

// Everything one source needs to make samples, built once.
struct Prepared {
    const DatasetSource* src = nullptr;
    std::unique_ptr<Scene> scene;
    std::unique_ptr<AerialRenderer> renderer;
    // ignore: null without an ignore_map; unlabelled: null without unlabelled boundaries.
    std::unique_ptr<hdmap::SegmentIndex> labels, ignore, unlabelled;
    std::unique_ptr<tiling::RoadNetwork> network;
    std::vector<int> lanes;  // per network road, from the simulated OSM's tags
    double length_m = 0;
};

Prepared prepare(const DatasetSource& src, std::size_t index, const DatasetConfig& cfg, double max_margin_m) {
    Prepared p;
    p.src = &src;
    SceneConfig sc;
    sc.seed = hash_seed(cfg.seed, {401, index});
    sc.surface_gap_close_m = cfg.surface_gap_close_m;
    sc.vehicle_free_lane_kinds = cfg.vehicle_free_lane_kinds;
    // The map as painted (recoloured where broken_to_yellow_share applies), then as labelled (less its unlabelled
    // boundaries); the scene and the segment indices copy what they need, so the copies live only here.
    std::optional<hdmap::Map> recoloured, labelled;
    const hdmap::Map* map = &src.map;
    if (cfg.broken_to_yellow_share > 0 && !src.is_aerial() && !src.validation)
        map = &recoloured.emplace(
            recolour_broken_lines(src.map, cfg.broken_to_yellow_share, hash_seed(cfg.seed, {404, index})));
    if (!src.is_aerial()) {
        p.scene = std::make_unique<Scene>(build_scene(*map, sc, src.extra_surface));
        p.renderer = std::make_unique<AerialRenderer>(*p.scene, sc.seed);
    }
    if (!src.unlabelled_boundaries.empty()) {
        hdmap::Map lines;  // the unlabelled boundaries alone (an index reads only the boundaries)
        labelled.emplace(*map);
        for (const int b : src.unlabelled_boundaries) {
            lines.boundaries.push_back(map->boundaries.at(static_cast<std::size_t>(b)));
            labelled->boundaries[static_cast<std::size_t>(b)].type = hdmap::BoundaryType::kNone;  // no lane class
        }
        p.unlabelled = std::make_unique<hdmap::SegmentIndex>(lines);
        map = &*labelled;
    }
    p.labels = std::make_unique<hdmap::SegmentIndex>(*map);
    if (!src.ignore_map.boundaries.empty()) p.ignore = std::make_unique<hdmap::SegmentIndex>(src.ignore_map);
    OsmErrorConfig oc = cfg.osm;
    oc.seed = hash_seed(cfg.seed, {402, index});
    const SimulatedOsm osm = simulate_osm(src.roads, src.junctions, oc);
    std::vector<tiling::LocalRoad> roads;
    for (const OsmWay& w : osm.ways) {
        tiling::LocalRoad r;
        r.way_id = w.id;
        for (std::int64_t id : w.node_ids) r.points_local.push_back(osm.node(id).p_local);
        const int lanes = src.roads[static_cast<std::size_t>(w.source_road)].lanes();
        r.width_m = 3.5 * lanes;  // as host/tiling's road_width_m does from a lanes tag
        roads.push_back(std::move(r));
        p.lanes.push_back(lanes);
    }
    p.network = std::make_unique<tiling::RoadNetwork>(
        tiling::make_road_network(std::move(roads), src.map.frame(), 1.0, max_margin_m));
    for (const auto& r : p.network->roads) p.length_m += r.length_m;
    return p;
}

// Every class's pixels of the boundaries, OR-ed into one 0/255 plane and grown by dilate_px (Chebyshev).
cv::Mat grown_lines(const hdmap::SegmentIndex& lines, const geo::TileGeometry& g, int dilate_px) {
    std::vector<cv::Mat> e;
    cv::split(hdmap::rasterize_lanes(lines, g), e);
    cv::Mat out;
    cv::max(e[0], e[1], out);
    cv::max(out, e[2], out);
    out *= 255;
    if (dilate_px > 0) {
        const int k = 2 * dilate_px + 1;
        cv::dilate(out, out, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
    }
    return out;
}

void write_sample(const Prepared& p, const tiling::TileSpec& spec, const DatasetConfig& cfg, std::uint64_t seed,
                  const std::string& stem, nlohmann::json& meta) {
    cv::Mat rgb, inside;
    if (p.src->is_aerial())
        cut_aerial(*p.src, spec.geometry, rgb, inside);
    else
        p.renderer->render(spec.geometry, random_variation(seed, cfg.variation), rgb);
    cv::Mat mask = tiling::render_road_mask(*p.network, spec.geometry, cfg.mask);
    if (!inside.empty()) mask &= inside;
    cv::Mat masked = cv::Mat::zeros(rgb.size(), rgb.type());
    rgb.copyTo(masked, mask);
    cv::Mat lanes = hdmap::rasterize_lanes(*p.labels, spec.geometry);
    // Outside the real image there is nothing to see: no label either; likewise outside the road mask.
    if (!inside.empty()) lanes.setTo(cv::Scalar::all(0), inside == 0);
    if (!cfg.keep_labels_outside_mask) lanes.setTo(cv::Scalar::all(0), mask == 0);
    std::vector<cv::Mat> ch;
    cv::split(lanes, ch);
    cv::Mat lanes_bgr, rgb_bgr;
    cv::merge(std::vector<cv::Mat>{ch[2] * 255, ch[1] * 255, ch[0] * 255}, lanes_bgr);  // file R = channel 0
    cv::cvtColor(masked, rgb_bgr, cv::COLOR_RGB2BGR);
    if (!cv::imwrite(stem + ".rgb.png", rgb_bgr) || !cv::imwrite(stem + ".lanes.png", lanes_bgr))
        throw Error(stem + ": cannot write the sample's PNGs");
    if (p.ignore || p.src->unscored_classes || p.unlabelled) {
        // Every class's pixels of the ignore boundaries, grown by ignore_dilate_px; outside the road mask too
        // (unknown there as well, whatever keep_labels_outside_mask says), not outside the real image (no labels
        // there either: nothing to see).
        cv::Mat ignore = p.ignore ? grown_lines(*p.ignore, spec.geometry, cfg.ignore_dilate_px)
                                  : cv::Mat::zeros(lanes.size(), CV_8UC1);
        if (p.unlabelled) {
            // Unlabelled lines: grown like the ignore boundaries, but a pixel of another label stays scored (a
            // vehicle lane's edge a few decimetres from a cycle track's is still that lane's).
            cv::Mat un = grown_lines(*p.unlabelled, spec.geometry, cfg.ignore_dilate_px);
            std::vector<cv::Mat> lab;
            cv::split(lanes, lab);
            un.setTo(0, (lab[0] | lab[1] | lab[2]) != 0);
            cv::max(ignore, un, ignore);
        }
        cv::Mat out = ignore;
        if (p.src->unscored_classes) {
            // One channel per class (file R = class 0, as the labels): an unscored class is ignored everywhere.
            std::vector<cv::Mat> c(3);
            for (int k = 0; k < 3; ++k)
                c[k] = (p.src->unscored_classes >> k) & 1 ? cv::Mat(ignore.size(), CV_8UC1, cv::Scalar(255))
                                                          : ignore.clone();
            cv::merge(std::vector<cv::Mat>{c[2], c[1], c[0]}, out);
        }
        if (!inside.empty()) out.setTo(cv::Scalar::all(0), inside == 0);
        if (!cv::imwrite(stem + ".ignore.png", out)) throw Error(stem + ": cannot write " + stem + ".ignore.png");
    }
    const tiling::RoadFit fit = tiling::fit_road_shape(p.network->roads[spec.road], spec);
    meta = {
        {"coeffs", {fit.coeffs[0], fit.coeffs[1], fit.coeffs[2]}},
        {"lanes", p.lanes[spec.road]},
        {"source", p.src->name},
        // How the label was made: "exact" (rendered from the map that painted the image) or "derived" (from an
        // aerial tile's lane centre lines by a convention, docs/design/hdmap.md): a trainer can keep a head per kind.
        {"label_source", p.src->is_aerial() ? "derived" : "exact"},
        {"centre_local", {spec.geometry.centre_local.x(), spec.geometry.centre_local.y()}},
        {"heading_rad", spec.geometry.heading_rad},
        {"gsd_m_per_px", spec.geometry.gsd_m_per_px},
        {"fit_degree", fit.degree},
        {"steep", fit.steep}};
    std::ofstream(stem + ".json") << meta.dump() << "\n";
}

}  // namespace

int unscore_lane_kinds(DatasetSource& src, const std::vector<std::string>& kinds) {
    // Per boundary: bounds a lane of the kinds / of another kind.
    std::vector<char> of_kind(src.map.boundaries.size(), 0), of_other(src.map.boundaries.size(), 0);
    for (const hdmap::Lane& lane : src.map.lanes) {
        const bool k = std::find(kinds.begin(), kinds.end(), lane.kind) != kinds.end();
        for (const auto* side : {&lane.left, &lane.right})
            for (const int b : *side) (k ? of_kind : of_other).at(static_cast<std::size_t>(b)) = 1;
    }
    int n = 0;
    for (std::size_t b = 0; b < of_kind.size(); ++b)
        if (of_kind[b] && !of_other[b]) {
            src.unlabelled_boundaries.push_back(static_cast<int>(b));
            ++n;
        }
    return n;
}

hdmap::Map recolour_broken_lines(const hdmap::Map& map, double share, std::uint64_t seed) {
    hdmap::Map out = map;
    Rng rng(seed);
    for (hdmap::Boundary& b : out.boundaries)
        if (b.type == hdmap::BoundaryType::kWhiteBroken && rng.chance(share))
            b.type = hdmap::BoundaryType::kYellowBroken;
    return out;
}

DatasetReport write_dataset(const std::vector<DatasetSource>& sources, const DatasetConfig& cfg,
                            const std::string& dir) {
    if (sources.empty()) throw Error("dataset: no sources");
    if (cfg.tiles < 1) throw Error("dataset: --tiles must be at least 1");
    if (!(cfg.broken_to_yellow_share >= 0 && cfg.broken_to_yellow_share <= 1))
        throw Error("dataset: the broken-to-yellow share must lie in [0, 1]");
    std::vector<Prepared> prep;
    for (std::size_t i = 0; i < sources.size(); ++i) prep.push_back(prepare(sources[i], i, cfg, cfg.mask.margin_m));
    bool any_val = false, any_train = false;
    for (const auto& s : sources) (s.validation ? any_val : any_train) = true;
    const int n_val = !any_train ? cfg.tiles
                      : any_val  ? std::max(1, static_cast<int>(std::lround(cfg.val_share * cfg.tiles)))
                                 : 0;
    const int n_train = !any_train ? 0 : std::max(1, cfg.tiles - n_val);
    DatasetReport rep;
    nlohmann::json manifest;
    manifest["format"] =
        "<split>/<id>.rgb.png (masked RGB), <id>.lanes.png (0/255: R white broken, G white solid, "
        "B yellow), <id>.json {coeffs, lanes, label_source (exact | derived), ...}; <id>.ignore.png where present "
        "(8-bit gray 0/255: "
        "255 = not scored in any class, neither lane nor background: the aerial tiles' derived outer "
        "lane edges, rasterized as the labels and dilated by ignore_dilate_px; RGB like the labels, "
        "255 = that class not scored, for sources in unscored_classes)";
    manifest["ignore_dilate_px"] = cfg.ignore_dilate_px;
    for (const auto& src : sources)
        if (src.unscored_classes) {
            nlohmann::json names = nlohmann::json::array();
            for (int k = 0; k < 3; ++k)
                if ((src.unscored_classes >> k) & 1) names.push_back(k == 0 ? "broken" : k == 1 ? "solid" : "yellow");
            manifest["unscored_classes"][src.name] = names;
        }
    for (const auto& src : sources)
        if (!src.unlabelled_boundaries.empty())
            manifest["unlabelled_boundaries"][src.name] = src.unlabelled_boundaries.size();
    manifest["seed"] = cfg.seed;
    // Recorded only when on, so that a dataset of the renders before the closing existed (0) keeps its bytes.
    if (cfg.surface_gap_close_m > 0) manifest["surface_gap_close_m"] = cfg.surface_gap_close_m;
    if (cfg.broken_to_yellow_share > 0) manifest["broken_to_yellow_share"] = cfg.broken_to_yellow_share;
    manifest["vehicle_free_lane_kinds"] = cfg.vehicle_free_lane_kinds;
    manifest["tile_px"] = cfg.tile_px;
    manifest["gsd_m_per_px"] = cfg.gsd_m_per_px;
    for (const std::string split : {"train", "val"}) {
        const bool val = split == "val";
        const int count = val ? n_val : n_train;
        if (count == 0) continue;
        std::vector<const Prepared*> pool;
        std::vector<double> weight;  // sampling weight per pool entry: road length, or the aerial share
        double aerial_m = 0, rendered_m = 0;
        for (const Prepared& p : prep)
            if (p.src->validation == val) {
                pool.push_back(&p), weight.push_back(p.length_m);
                (p.src->is_aerial() ? aerial_m : rendered_m) += p.length_m;
            }
        if (cfg.aerial_share >= 0 && aerial_m > 0 && rendered_m > 0)
            for (std::size_t i = 0; i < pool.size(); ++i)
                weight[i] *=
                    pool[i]->src->is_aerial() ? cfg.aerial_share / aerial_m : (1 - cfg.aerial_share) / rendered_m;
        double total = 0;
        for (const double w : weight) total += w;
        fs::create_directories(fs::path(dir) / split);
        Rng rng(hash_seed(cfg.seed, {403, val ? 1u : 0u}));
        for (int k = 0; k < count; ++k) {
            // A source and a road by length, a point on it at random: tiles spread like road kilometres.
            double pick = rng.uniform(0, total);
            const Prepared* p = pool.back();
            for (std::size_t i = 0; i < pool.size(); ++i)
                if ((pick -= weight[i]) <= 0) {
                    p = pool[i];
                    break;
                }
            double rpick = rng.uniform(0, p->length_m);
            std::size_t road = p->network->roads.size() - 1;
            for (std::size_t r = 0; r < p->network->roads.size(); ++r)
                if ((rpick -= p->network->roads[r].length_m) <= 0) {
                    road = r;
                    break;
                }
            const tiling::LocalRoad& lr = p->network->roads[road];
            tiling::TileSpec spec;
            spec.road = road;
            spec.s_m = rng.uniform(0, lr.length_m);
            spec.road_heading_rad = tiling::road_heading_rad(lr, spec.s_m, cfg.heading_half_window_m);
            spec.geometry.centre_local = lr.point_at(spec.s_m);
            spec.geometry.heading_rad = spec.road_heading_rad;
            spec.geometry.width_px = spec.geometry.height_px = cfg.tile_px;
            spec.geometry.gsd_m_per_px = cfg.gsd_m_per_px;
            char id[32];
            std::snprintf(id, sizeof id, "%06d", k);
            nlohmann::json meta;
            write_sample(*p, spec, cfg, rng.next(), (fs::path(dir) / split / id).string(), meta);
            ++rep.per_source[p->src->name];
            (val ? rep.val : rep.train) += 1;
        }
        for (const Prepared* p : pool)
            manifest["splits"][split]["sources"].push_back({{"name", p->src->name}, {"road_length_m", p->length_m}});
        manifest["splits"][split]["samples"] = count;
    }
    for (const auto& [name, n] : rep.per_source) manifest["samples_per_source"][name] = n;
    std::ofstream(fs::path(dir) / "manifest.json") << manifest.dump(2) << "\n";
    return rep;
}

}  // namespace host::world
