// sio-world dataset: training samples rendered from real HD maps and procedural towns.
#include <chrono>
#include <iostream>
#include <memory>
#include <set>

#include "commands.h"
#include "osm_error_options.h"
#include "host/world/dataset.h"
#include "host/world/sources.h"
#include "host/world/town.h"

namespace sio_world {
namespace {

struct DatasetArgs {
    std::string out, data_dir = SIO_DEFAULT_DATA_DIR;
    int tiles = 100, towns = 0;
    std::uint64_t seed = 1;
    double town_km = 1.5, val_share = 0.15, aerial_share = -1.0, shift_max_px = 3.0;
    std::vector<double> town_yellow{0.0, 0.0};  // broken, solid yellow centre-line shares (TownConfig)
    double town_edges = 1.0;                    // TownConfig::edge_line_share
    double town_unmarked = 0.0;                 // TownConfig::unmarked_share
    double town_cycle_tracks = 0.0;             // TownConfig::cycle_track_share
    bool vehicles_on_bike_lanes = false;        // clears DatasetConfig::vehicle_free_lane_kinds
    std::vector<double> town_lane_widths{host::world::TownConfig{}.lane_width_min_m,
                                         host::world::TownConfig{}.lane_width_max_m};
    double gap_close_m = host::world::SceneConfig{}.surface_gap_close_m;
    double broken_to_yellow = 0.0;  // DatasetConfig::broken_to_yellow_share
    std::vector<std::string> maps, val, aerial;
    bool keep_outside = false;
    std::string aerial_edges = "solid";
    std::vector<std::string> aerial_unscored;  // class names: broken, solid, yellow
    std::vector<std::string> unscored_kinds;   // lane kinds whose own boundaries are painted, not labelled
    host::world::OsmErrorConfig osm;           // the simulated prior's error (seed derived per source)
};

void run(const DatasetArgs& a) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<host::world::DatasetSource> sources;
    for (const std::string& name : a.maps)
        for (const host::world::NamedMap& m : host::world::named_maps(name, a.data_dir + "/hdmaps"))
            sources.push_back(host::world::source_from_map(m.name, host::world::load_hd_map(m.path)));
    if (!a.unscored_kinds.empty())
        for (auto& s : sources) {
            const int n = host::world::unscore_lane_kinds(s, a.unscored_kinds);
            std::cerr << "sio-world dataset: " << s.name << ": " << n << " boundaries of lanes of kind";
            for (const auto& k : a.unscored_kinds) std::cerr << " " << k;
            std::cerr << " painted, not labelled, not scored\n";
        }
    host::hdmap::BoundaryDerivation derivation;
    derivation.outer_edges = a.aerial_edges == "solid";
    std::uint8_t unscored = 0;
    for (const std::string& c : a.aerial_unscored) unscored |= c == "broken" ? 1 : c == "solid" ? 2 : 4;
    for (const std::string& name : a.aerial)
        sources.push_back(
            host::world::source_from_aerial_lanes(name, a.data_dir + "/aerial-lanes/" + name + "_lanes.json", 0.25,
                                                  derivation, a.aerial_edges == "ignore", unscored));
    for (int k = 0; k < a.towns; ++k) {
        host::world::TownConfig tc;
        tc.seed = host::world::hash_seed(a.seed, {501, static_cast<std::uint64_t>(k)});
        tc.target_road_length_m = a.town_km * 1000;
        tc.broken_yellow_share = a.town_yellow[0], tc.solid_yellow_share = a.town_yellow[1];
        tc.edge_line_share = a.town_edges;
        tc.unmarked_share = a.town_unmarked;
        tc.cycle_track_share = a.town_cycle_tracks;
        tc.lane_width_min_m = a.town_lane_widths[0], tc.lane_width_max_m = a.town_lane_widths[1];
        host::world::Town town = host::world::generate_town(tc);
        host::world::DatasetSource s;
        s.name = "town-" + std::to_string(k);
        s.map = std::move(town.map);
        s.extra_surface = std::move(town.extra_surface);
        s.roads = std::move(town.roads);
        s.junctions = std::move(town.junctions);
        sources.push_back(std::move(s));
    }
    if (sources.empty()) throw std::runtime_error("dataset: give --maps, --aerial and/or --towns");
    // Held out for validation: --val, else the last town (with two or more), else Austin, else nothing.
    std::set<std::string> val(a.val.begin(), a.val.end());
    if (val.empty()) {
        if (a.towns >= 2)
            val.insert("town-" + std::to_string(a.towns - 1));
        else
            for (const auto& s : sources)
                if (s.name == "argoverse-ATX" && sources.size() > 1) val.insert(s.name);
    }
    for (auto& s : sources) s.validation = val.count(s.name) > 0;
    if (val.empty())
        std::cerr << "sio-world dataset: no source held out for validation (give --val, or --towns >= 2)\n";
    host::world::DatasetConfig cfg;
    cfg.tiles = a.tiles;
    cfg.seed = a.seed;
    cfg.val_share = a.val_share;
    cfg.aerial_share = a.aerial_share;
    cfg.variation.shift_max_px = a.shift_max_px;
    cfg.keep_labels_outside_mask = a.keep_outside;
    cfg.surface_gap_close_m = a.gap_close_m;
    if (a.vehicles_on_bike_lanes) cfg.vehicle_free_lane_kinds.clear();
    cfg.broken_to_yellow_share = a.broken_to_yellow;
    cfg.osm = a.osm;
    const host::world::DatasetReport rep = host::world::write_dataset(sources, cfg, a.out);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << a.out << ": " << rep.train << " train, " << rep.val << " val samples in " << secs << " s;";
    for (const auto& [name, n] : rep.per_source)
        std::cout << " " << name << (val.count(name) ? " (val)" : "") << " " << n;
    std::cout << "\n";
}

}  // namespace

void add_dataset(CLI::App& app) {
    auto a = std::make_shared<DatasetArgs>();
    CLI::App* c = app.add_subcommand(
        "dataset", "Write training samples (masked RGB tile, lane label, road coefficients, lane count)");
    c->add_option("--out", a->out,
                  "output folder (<split>/<id>.rgb.png, .lanes.png, .json, [.ignore.png]; manifest.json)")
        ->required();
    c->add_option("--tiles", a->tiles, "number of samples in all")->check(CLI::PositiveNumber);
    c->add_option("--seed", a->seed, "seed");
    c->add_option("--maps", a->maps, "real HD maps: karlsruhe, argoverse, argoverse-PIT|ATX|MIA, apollo, opendrive")
        ->delimiter(',');
    c->add_option("--aerial", a->aerial, "real aerial-lanes tiles: sat_1, sat_2, ... (data-dir/aerial-lanes)")
        ->delimiter(',');
    c->add_option("--aerial-outer-edges", a->aerial_edges,
                  "outer lane edges of --aerial tiles: solid (labelled white solid), none (not labelled: kerbs) or "
                  "ignore (not labelled, and written to <id>.ignore.png: excluded from the loss and the metrics)")
        ->check(CLI::IsMember({"solid", "none", "ignore"}));
    c->add_option(
         "--aerial-unscored-classes", a->aerial_unscored,
         "classes the --aerial tiles' derived labels cannot tell, left out of the loss and the metrics on those "
         "tiles (<id>.ignore.png becomes RGB, one channel per class): broken, solid, yellow")
        ->delimiter(',')
        ->check(CLI::IsMember({"broken", "solid", "yellow"}));
    c->add_option(
         "--unscored-lane-kinds", a->unscored_kinds,
         "real HD maps: lanes of these source kinds (AV2 BIKE, Lanelet2 bicycle_lane, ...) keep their paint, but "
         "the boundaries only they have are not labelled and not scored (<id>.ignore.png)")
        ->delimiter(',');
    c->add_option("--aerial-share", a->aerial_share,
                  "share of the samples cut from --aerial tiles (default: by road length)");
    c->add_option("--shift-max-px", a->shift_max_px,
                  "misregistration of rendered images against their labels: up to this many pixels");
    c->add_option(
         "--surface-gap-close-m", a->gap_close_m,
         "renders: gaps in the road surface narrower than this (m) are asphalt; 0: as the shipped model's renders")
        ->check(CLI::NonNegativeNumber);
    c->add_option("--broken-to-yellow-share", a->broken_to_yellow,
                  "share of the rendered training maps' white broken lines painted and labelled yellow broken instead "
                  "(colour, not place, tells the two apart; default 0)")
        ->check(CLI::Range(0.0, 1.0));
    c->add_flag("--vehicles-on-bike-lanes", a->vehicles_on_bike_lanes,
                "draw traffic on bike lanes too (the renders before session 12; default: none on lanes of kind BIKE, "
                "biking, BIKING, bicycle_lane)");
    add_osm_error_options(c, a->osm);
    c->add_flag("--keep-labels-outside-mask", a->keep_outside,
                "keep label pixels where the masked input is black (default: dropped)");
    c->add_option("--towns", a->towns, "number of procedural towns");
    c->add_option("--town-length-km", a->town_km, "road length of each town (km)");
    c->add_option("--town-yellow-shares", a->town_yellow,
                  "BROKEN,SOLID: shares of the towns' 1+1 streets with a single broken / solid yellow centre line "
                  "(the rest double yellow; default 0,0)")
        ->delimiter(',')
        ->expected(2);
    c->add_option("--town-edge-line-share", a->town_edges,
                  "share of the towns' streets with painted white solid edge lines (the rest: bare kerbs; default 1)")
        ->check(CLI::Range(0.0, 1.0));
    c->add_option(
         "--town-unmarked-share", a->town_unmarked,
         "share of the towns' two-way 1+1 streets with no paint at all (no centre line, bare kerbs; default 0)")
        ->check(CLI::Range(0.0, 1.0));
    c->add_option("--town-cycle-track-share", a->town_cycle_tracks,
                  "share of the towns' painted two-way streets with a two-way cycle track along one side (two bike "
                  "lanes divided by a broken yellow line, inside the kerb; default 0)")
        ->check(CLI::Range(0.0, 1.0));
    c->add_option("--town-lane-widths", a->town_lane_widths,
                  "MIN,MAX: the towns' lane widths in metres, drawn per street (default 3,3.6; 2.5 <= MIN <= MAX <= 5)")
        ->delimiter(',')
        ->expected(2);
    c->add_option("--val", a->val, "sources held out for validation (default: the last town, else argoverse-ATX)")
        ->delimiter(',');
    c->add_option("--val-share", a->val_share, "share of the samples drawn from the validation sources");
    c->add_option("--data-dir", a->data_dir, "the shared data folder (with hdmaps/, aerial-lanes/)");
    c->callback([a] { run(*a); });
}

}  // namespace sio_world
