#pragma once
// Opening the inputs a user has: an HD map in any supported format, and an imagery source by its kind.
#include "host/hdmap/map.h"
#include "host/imagery/imagery.h"

#include <memory>
#include <optional>
#include <string>

namespace pipeline {

// By suffix: .geojson (or a .json that is not an Argoverse log map) the project's GeoJSON, Argoverse 2 log map
// .json, Lanelet2 .osm, Apollo base_map .txt, OpenDRIVE .xodr, aerial-lanes *_lanes.json (derived boundaries;
// aerial_outer_edges false leaves the derived outer edges out, as the shipped model's training labels do). The
// map is expressed in the frame at `origin`.
host::hdmap::Map read_any_map(const std::string& path, const std::optional<host::geo::LatLon>& origin,
                              bool aerial_outer_edges = true);

// A folder: slippy tiles z/x/y; .tif/.tiff: GeoTIFF; an image with a world file (.pgw/.jgw/.tfw/.wld) in
// world_crs; aerial_lanes: an aerial-lanes tile georeferenced by its sibling *_lanes.json.
std::unique_ptr<host::imagery::ImagerySource> open_imagery(const std::string& path, const std::string& world_crs,
                                                           bool aerial_lanes);

}  // namespace pipeline
