#pragma once
// The simulated-OSM error on the command line (host/world/osm_sim.h OsmErrorConfig; defaults: the error measured
// on real OSM, docs/benchmarks/osm-offsets.md), shared by the commands that simulate OSM.
#include <CLI/CLI.hpp>

#include "host/world/osm_sim.h"

namespace sio_world {

inline void add_osm_error_options(CLI::App* c, host::world::OsmErrorConfig& cfg) {
    c->add_option("--offset-min", cfg.offset_min_m,
                  "smallest node displacement (m): every node's error is clamped to [min, max]")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--offset-max", cfg.offset_max_m, "largest node displacement (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--osm-shift-max", cfg.shift_max_m, "simulated OSM: the whole region shifted by up to this much (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--way-offset-median", cfg.way_offset_median_m, "simulated OSM: median lateral offset of a way (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--way-offset-p90", cfg.way_offset_p90_m, "simulated OSM: 90th percentile of the way offsets (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--drift-median", cfg.drift_sigma_median_m,
                  "simulated OSM: median standard deviation of a way's drift (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--drift-p90", cfg.drift_sigma_p90_m,
                  "simulated OSM: 90th percentile of the drift's standard deviation (m)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str();
    c->add_option("--drift-correlation", cfg.drift_correlation_m,
                  "simulated OSM: correlation length of the drift along a way (m)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
}

}  // namespace sio_world
