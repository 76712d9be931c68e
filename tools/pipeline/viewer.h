#pragma once
// The offline viewer of a run: DIR/index.html, a Leaflet page that opens from file:// with no network. It shows
// the lane lines by class, the lanelets with their driving direction, the ground truth and the unmatched edges of
// both maps (where the map is wrong), the OSM roads and the tile footprints, over the run's imagery resampled once
// into a small Web Mercator tile pyramid (DIR/viewer/tiles), with a popup per line, the metrics table and the A_m
// curve. The data are DIR/viewer/data.js (a script that sets a global: a file:// page may not fetch() JSON);
// Leaflet and the page are embedded in sio-mapper at build time (viewer_assets.h). docs/DESIGN.md "Viewer".
#include "pipeline.h"
#include "stages.h"

#include "host/eval/map_metrics.h"
#include "host/hdmap/map.h"
#include "host/imagery/imagery.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace pipeline {

struct ViewerInputs {
    const Region* region = nullptr;                      // the roads, the tiles and the bounds
    const RunResult* result = nullptr;                   // the summary figures
    const host::hdmap::Map* map = nullptr;               // the lines (map.geojson)
    const host::hdmap::Map* lanelets = nullptr;          // the lanelets (map.osm, lanes.geojson); may be null
    const host::hdmap::Map* ground_truth = nullptr;      // may be null
    const host::eval::EdgeMatching* matching = nullptr;  // the metrics' edge matching; null without ground truth
    host::imagery::ImagerySource* imagery = nullptr;     // null in runs without imagery (no base layer)
    nlohmann::json metrics;                              // metrics.json's content; null without ground truth
    std::string lane_source;
};

// The base layer's size: at most this many 256 px tiles at the finest zoom, whose ground resolution is at most
// the tiles' (0.25 m); a larger region gets a coarser finest zoom (Leaflet enlarges it beyond).
inline constexpr int kViewerMaxTilesPerZoom = 256;

// Writes index.html, viewer/data.js, viewer/tiles/Z/X/Y.jpg and the static web files into dir, each atomically.
void write_viewer(const std::filesystem::path& dir, const ViewerInputs& in);

}  // namespace pipeline
