#pragma once
// A simulation of OpenStreetMap: road centre lines with the errors real OSM has (a shift of the whole region, a
// lateral offset of each way that drifts along it, node displacement at junctions, simplified geometry, OSM-like
// node spacing), written as OSM XML that host/osm read_roads reads. See docs/design/world.md "Simulated OSM".
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "host/geo/geo.h"
#include "host/world/road.h"

namespace host::world {

// The error of real OSM, measured on the Miami 2024 export over the aerial-lanes tiles sat_19-21 against their
// lane graphs (`sio-world osm-offsets`, docs/benchmarks/osm-offsets.md): a node's displacement from the true road
// centre is a shift of the whole region (the imagery's georeference against OSM) + the way's own lateral offset + a
// drift along the way. The way and drift figures are calibrated so that a simulated prior of those tiles, measured
// by the same command, gives what real OSM gives there (like for like: the drift moves a way's median too).
struct OsmErrorConfig {
    std::uint64_t seed = 1;
    // The whole region moves by one vector: random direction, magnitude uniform in [0, shift_max_m]. Measured (the
    // fitted shift): 1.30, 0.08, 0.38 m on sat_19, 20, 21.
    double shift_max_m = 1.3;
    // Each way's own lateral offset: random side, magnitude log-normal with this median and 90th percentile.
    // Real OSM per way after the shift (131 ways of the surface classes): median 0.44, p90 1.93, max 5.4 m; these
    // values measure as median 0.46, p90 1.86 on simulated priors of the same tiles (9 priors: 3 tiles x 3 seeds).
    double way_offset_median_m = 0.30, way_offset_p90_m = 2.0;
    // Along the way the offset wanders: an AR(1) sequence at knots every drift_step_m (about real OSM's median node
    // spacing, 11 m), correlated over drift_correlation_m (measured: 13 m), linear in between (which averages the
    // knots' variance down to (2 + rho) / 3, rho = exp(-step / correlation)); the knots' standard deviation per way
    // log-normal with this median and p90. Real samples about their way's offset, where the truth keeps the way's
    // usual lane count: median 0.13, p90 0.62 m; simulated priors: 0.12, 0.63 m.
    double drift_sigma_median_m = 0.4, drift_sigma_p90_m = 1.2;
    double drift_correlation_m = 13.0, drift_step_m = 10.0;
    // Every node's displacement is clamped to [offset_min_m, offset_max_m]: above the largest measured way offset
    // plus the largest shift.
    double offset_min_m = 0.0, offset_max_m = 8.0;
    double junction_blend_m = 25.0;  // near a shared junction node the offset turns into that node's
    // Douglas-Peucker tolerance per way: mappers trace with few nodes on straights, more on curves (not measured).
    double simplify_min_m = 0.3, simplify_max_m = 1.2;
    double max_node_spacing_m = 120.0;  // longer straight segments get intermediate nodes (real: p99 125 m)
};

using OsmTags = std::vector<std::pair<std::string, std::string>>;

struct OsmNode {
    std::int64_t id = 0;
    Eigen::Vector2d p_local = Eigen::Vector2d::Zero();
    double error_m = 0.0;  // its displacement from the true centre line (the simulated error)
    OsmTags tags;
};
struct OsmWay {
    std::int64_t id = 0;
    std::vector<std::int64_t> node_ids;
    OsmTags tags;
    int source_road = 0;  // index into the input roads
};
struct SimulatedOsm {
    Eigen::Vector2d shift_m = Eigen::Vector2d::Zero();  // the region's shift (OsmErrorConfig::shift_max_m)
    std::vector<OsmNode> nodes;                         // ids 1..; junction j is node j + 1
    std::vector<OsmWay> ways;
    const OsmNode& node(std::int64_t id) const { return nodes[static_cast<std::size_t>(id - 1)]; }
};

// Throws Error for an inconsistent configuration (min > max, a p90 below its median, negative values).
SimulatedOsm simulate_osm(const std::vector<CentrelineRoad>& roads, const std::vector<Eigen::Vector2d>& junctions,
                          const OsmErrorConfig& config);

// OSM XML 0.6; to_wgs84 maps local points to WGS84; comment goes into an XML comment at the top (provenance).
std::string to_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                       const std::string& comment);
void write_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                   const std::string& comment, const std::string& path);

}  // namespace host::world
