// sio-world town: a procedural town with ground truth, simulated OSM, GeoTIFF imagery and provenance.
// sio-world osm-prior: simulated OSM for a real aerial-lanes tile, from its lane graph.
#include <chrono>
#include <iostream>
#include <memory>

#include "commands.h"
#include "osm_error_options.h"
#include "host/hdmap/aerial_lanes.h"
#include "host/world/lane_roads.h"
#include "host/world/sources.h"
#include "host/world/town_io.h"

namespace sio_world {
namespace {

struct TownArgs {
    std::uint64_t seed = 1;
    double length_km = 3.0;
    double town_km = 0.0;  // > 0: a county of towns of this size
    double lat = 49.0069, lon = 8.4037;
    std::string out;
};

void run_town(const TownArgs& a) {
    const auto t0 = std::chrono::steady_clock::now();
    host::world::TownWriteConfig cfg;
    cfg.town.seed = a.seed;
    cfg.town.target_road_length_m = a.length_km * 1000.0;
    cfg.town.county_town_m = a.town_km * 1000.0;
    cfg.town.origin = {a.lat, a.lon};
    const host::world::TownFiles f = host::world::write_town(cfg, a.out);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << a.out << ": " << f.road_length_m / 1000.0 << " km of road, " << f.osm_ways << " OSM ways; generate "
              << f.seconds_generate << " s, render " << f.seconds_render << " s, write " << f.seconds_write
              << " s, total " << total << " s\n";
}

struct PriorArgs {
    std::string lanes, map, out;
    std::uint64_t seed = 1;
    host::world::OsmErrorConfig osm;  // the measured error unless flags say otherwise
    bool lone_lines = true;
    bool junctions = true;  // derived roads share nodes where they meet (host/world derive_road_network)
};

// The derived roads, joined at junctions unless asked not to.
host::world::DerivedRoads derived_roads(const PriorArgs& a, const host::hdmap::LaneGraph& lanes,
                                        const host::hdmap::LaneGraph& extra) {
    if (a.junctions) return host::world::derive_road_network(lanes, extra);
    host::world::DerivedRoads net;
    net.roads = host::world::roads_from_lane_graph(lanes);
    net.from_lanes = net.roads.size();
    for (auto& r : host::world::roads_from_lane_graph(extra)) net.roads.push_back(std::move(r));
    return net;
}

// An HD map of any format: roads from its lanes' centre lines, written through the map's own frame.
void run_map_prior(const PriorArgs& a) {
    const host::hdmap::Map map = host::world::load_hd_map(a.map);
    const host::hdmap::LaneGraph lanes = host::world::lane_graph_of(map);
    const host::world::DerivedRoads net =
        derived_roads(a, lanes, a.lone_lines ? host::world::lone_line_graph(map) : host::hdmap::LaneGraph{});
    const auto& roads = net.roads;
    host::world::OsmErrorConfig cfg = a.osm;
    cfg.seed = a.seed;
    const host::world::SimulatedOsm osm = host::world::simulate_osm(roads, net.junctions, cfg);
    const host::geo::LocalFrame frame = map.frame();
    host::world::write_osm_xml(
        osm, [&](const Eigen::Vector2d& p) { return frame.to_wgs84(p); },
        "SIMULATED OpenStreetMap for " + a.map +
            ": road centre lines derived from the map's lane centre lines with "
            "simulated mapping error (sio-world osm-prior); not real OSM data",
        a.out);
    std::cout << a.out << ": " << osm.ways.size() << " ways from " << roads.size() << " derived roads ("
              << net.from_lanes << " from lane centre lines, " << roads.size() - net.from_lanes
              << " from painted lines that bound no lane)\n";
}

void run_prior(const PriorArgs& a) {
    if (!a.map.empty()) return run_map_prior(a);
    if (a.lanes.empty()) throw std::runtime_error("osm-prior needs --lanes or --map");
    const host::hdmap::AerialLanesTile tile = host::hdmap::read_aerial_lanes(a.lanes);
    const host::world::DerivedRoads net = derived_roads(a, tile.graph, {});
    const auto& roads = net.roads;
    host::world::OsmErrorConfig cfg = a.osm;
    cfg.seed = a.seed;
    const host::world::SimulatedOsm osm = host::world::simulate_osm(roads, net.junctions, cfg);
    // The tile's own (approximate) georeference, so the ways line up with the JPEG as the imagery reads it.
    const host::geo::LatLon c = tile.centre_wgs84();
    const double cos_lat = std::cos(tile.corner_sw.lat_deg * M_PI / 180.0);
    host::world::write_osm_xml(
        osm,
        [&](const Eigen::Vector2d& p) {
            return host::geo::LatLon{c.lat_deg + p.y() / 111111.0, c.lon_deg + p.x() / 111111.0 / cos_lat};
        },
        "SIMULATED OpenStreetMap for " + a.lanes +
            ": road centre lines derived from the tile's lane graph with simulated "
            "mapping error (sio-world osm-prior); not real OSM data",
        a.out);
    std::cout << a.out << ": " << osm.ways.size() << " ways from " << roads.size() << " derived roads, "
              << net.junctions.size() << " junctions\n";
}

}  // namespace

void add_town(CLI::App& app) {
    auto a = std::make_shared<TownArgs>();
    CLI::App* c =
        app.add_subcommand("town", "Generate a procedural town: map.geojson, roads.osm, imagery.tif, world.json");
    c->add_option("--seed", a->seed, "seed (the whole town follows from it)");
    c->add_option("--length-km", a->length_km,
                  "target road length (km); 0.4 is one block; up to 500 (~6 GB of memory to render)")
        ->check(CLI::Range(0.05, 500.0));
    c->add_option("--town-km", a->town_km,
                  "a county instead of one large grid: towns of about this much road (km) side by side, their main "
                  "roads joined, so that every size has the same make-up per km (the cost curve's regions); 0: one "
                  "town")
        ->check(CLI::Range(0.0, 500.0));
    c->add_option("--lat", a->lat, "origin latitude (deg)");
    c->add_option("--lon", a->lon, "origin longitude (deg)");
    c->add_option("--out", a->out, "output folder")->required();
    c->callback([a] { run_town(*a); });
}

void add_osm_prior(CLI::App& app) {
    auto a = std::make_shared<PriorArgs>();
    CLI::App* c = app.add_subcommand(
        "osm-prior", "Simulated OSM road centre lines for a real aerial-lanes tile or HD map (from its lanes)");
    c->add_option("--lanes", a->lanes, "sat_N_lanes.json of ../shared/data/aerial-lanes");
    c->add_option("--map", a->map, "or an HD map of any supported format (roads from its lane centre lines)");
    c->add_option("--seed", a->seed, "seed of the simulated error");
    add_osm_error_options(c, a->osm);
    c->add_flag(
        "!--lanes-only", a->lone_lines,
        "with --map: roads from lane centre lines only (by default painted lines that bound no lane add roads too)");
    c->add_flag("!--no-junctions", a->junctions,
                "leave the derived roads unjoined (by default roads that meet at an intersection share a node there, "
                "as OSM ways do)");
    c->add_option("--out", a->out, "output .osm")->required();
    c->callback([a] { run_prior(*a); });
}

}  // namespace sio_world
