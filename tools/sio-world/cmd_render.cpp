// sio-world render: one tile of an HD map as the renderer paints it, beside its label overlay.
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "host/hdmap/rasterize.h"
#include "host/world/render.h"
#include "host/world/sources.h"
#include "host/world/town.h"

namespace sio_world {
namespace {

struct RenderArgs {
    std::string map, out;
    double x = 0, y = 0, heading_deg = 0, gsd = 0.25;
    double gap_close_m = host::world::SceneConfig{}.surface_gap_close_m;
    int size = 512;
    int lane = -1;
    long town = 0;
    int zoom = 1;
    bool layers = false;
    std::uint64_t seed = 1;
    bool vary = false;
};

// The label over the image: white broken red, white solid green, yellow blue (the label's channel order).
cv::Mat overlay(const cv::Mat& rgb, const cv::Mat& lanes) {
    cv::Mat out = rgb.clone();
    const cv::Vec3b colours[3] = {{255, 40, 40}, {40, 255, 40}, {60, 120, 255}};
    for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x)
            for (int k = 0; k < 3; ++k)
                if (lanes.at<cv::Vec3b>(y, x)[k]) out.at<cv::Vec3b>(y, x) = colours[k];
    return out;
}

void run(const RenderArgs& a) {
    host::hdmap::Map map;
    std::vector<host::world::Polygon> extra;
    if (a.town > 0) {  // a procedural town of this seed (its junction pads and turning circles included)
        host::world::TownConfig tc;
        tc.seed = static_cast<std::uint64_t>(a.town);
        tc.target_road_length_m = 3000;
        host::world::Town town = host::world::generate_town(tc);
        map = std::move(town.map);
        extra = std::move(town.extra_surface);
    } else {
        if (a.map.empty()) throw std::runtime_error("render: give --map or --town");
        map = host::world::load_hd_map(a.map);
    }
    host::world::SceneConfig cfg;
    cfg.seed = a.seed;
    cfg.surface_gap_close_m = a.gap_close_m;
    const host::world::Scene scene = host::world::build_scene(map, cfg, extra);
    const host::world::AerialRenderer renderer(scene, a.seed);
    host::geo::TileGeometry tile;
    tile.centre_local = {a.x, a.y};
    if (a.lane >= 0) {  // centre on the middle of that lane
        const auto lines = host::world::lane_centrelines(map);
        const auto& l = lines.at(static_cast<std::size_t>(a.lane) % lines.size());
        if (!l.empty()) tile.centre_local = l[l.size() / 2];
    }
    tile.heading_rad = a.heading_deg * M_PI / 180.0;
    tile.width_px = tile.height_px = a.size;
    tile.gsd_m_per_px = a.gsd;
    host::world::TileVariation var;
    if (a.vary) var = host::world::random_variation(a.seed);
    cv::Mat rgb;
    host::world::RenderLayers layers;
    renderer.render(tile, var, rgb, &layers);
    host::hdmap::RasterOptions ro;
    const cv::Mat lanes = host::hdmap::rasterize_lanes(map, tile, ro);
    cv::Mat both;
    cv::hconcat(rgb, overlay(rgb, lanes), both);
    if (a.layers) {  // lane paint red, distractors green, road blue
        cv::Mat l;
        cv::merge(std::vector<cv::Mat>{layers.lane_paint, layers.distractor_paint, layers.road / 3}, l);
        cv::hconcat(both, l, both);
    }
    if (a.zoom > 1) cv::resize(both, both, cv::Size(), a.zoom, a.zoom, cv::INTER_NEAREST);
    cv::cvtColor(both, both, cv::COLOR_RGB2BGR);
    if (!cv::imwrite(a.out, both)) throw std::runtime_error(a.out + ": cannot write");
    std::cout << a.out << ": " << scene.vehicles.size() << " vehicles, " << scene.trees.size() << " trees, "
              << scene.buildings.size() << " buildings, " << scene.distractors.size()
              << " distractor marks in the scene\n";
}

}  // namespace

void add_render(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    CLI::App* c = app.add_subcommand("render", "Render one tile of an HD map beside its label overlay (PNG)");
    c->add_option("--map", a->map, "HD map file (.osm Lanelet2, .json Argoverse 2, .xodr, .txt Apollo, .geojson)");
    c->add_option("--town", a->town, "instead of --map: the 3 km procedural town of this seed (> 0)");
    c->add_option("--x", a->x, "tile centre, local frame x (m, east)");
    c->add_option("--y", a->y, "tile centre, local frame y (m, north)");
    c->add_option("--lane", a->lane, "centre the tile on the middle of this lane (index, modulo the lane count)");
    c->add_option("--heading-deg", a->heading_deg, "tile heading (0 = north-up)");
    c->add_option("--size", a->size, "tile size (px)");
    c->add_option("--gsd", a->gsd, "ground sampling distance (m/px)");
    c->add_option("--surface-gap-close-m", a->gap_close_m,
                  "gaps in the road surface narrower than this (m) are asphalt (0: off)")
        ->check(CLI::NonNegativeNumber);
    c->add_option("--seed", a->seed, "scene seed");
    c->add_option("--zoom", a->zoom, "enlarge the picture this many times (nearest neighbour, for viewing)");
    c->add_flag("--layers", a->layers, "add a third panel: lane paint (red), distractor paint (green), road (blue)");
    c->add_flag("--vary", a->vary, "apply a random imaging variation (colour, blur, noise, JPEG, shift)");
    c->add_option("--out", a->out, "output PNG")->required();
    c->callback([a] { run(*a); });
}

}  // namespace sio_world
