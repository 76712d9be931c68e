#pragma once
// A simulation of OpenStreetMap: road centre lines with the errors real OSM has (a lateral offset of the whole
// way, node displacement at junctions, simplified geometry, OSM-like node spacing), written as OSM XML that
// host/osm read_roads reads. See docs/design/world.md "Simulated OSM".
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "host/geo/geo.h"
#include "host/world/road.h"

namespace host::world {

struct OsmErrorConfig {
    std::uint64_t seed = 1;
    // Every node lies this far from the true centre line (displacement magnitude, metres).
    double offset_min_m = 0.5, offset_max_m = 3.0;
    double offset_wavelength_m = 200.0;  // the lateral offset drifts slowly along a way
    double junction_blend_m = 25.0;      // near a shared junction node the offset turns into that node's
    // Douglas-Peucker tolerance per way: mappers trace with few nodes on straights, more on curves.
    double simplify_min_m = 0.3, simplify_max_m = 1.2;
    double max_node_spacing_m = 120.0;  // longer straight segments get intermediate nodes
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
    std::vector<OsmNode> nodes;  // ids 1..; junction j is node j + 1
    std::vector<OsmWay> ways;
    const OsmNode& node(std::int64_t id) const { return nodes[static_cast<std::size_t>(id - 1)]; }
};

// Throws Error for an inconsistent configuration (min > max, negative values).
SimulatedOsm simulate_osm(const std::vector<CentrelineRoad>& roads, const std::vector<Eigen::Vector2d>& junctions,
                          const OsmErrorConfig& config);

// OSM XML 0.6; to_wgs84 maps local points to WGS84; comment goes into an XML comment at the top (provenance).
std::string to_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                       const std::string& comment);
void write_osm_xml(const SimulatedOsm& osm, const std::function<geo::LatLon(const Eigen::Vector2d&)>& to_wgs84,
                   const std::string& comment, const std::string& path);

}  // namespace host::world
