#pragma once
// A procedural town on disk: ground truth, simulated OSM, imagery and provenance, as `sio-world town` writes it.
#include <string>

#include "host/world/mosaic.h"
#include "host/world/osm_sim.h"
#include "host/world/scene.h"
#include "host/world/town.h"

namespace host::world {

struct TownWriteConfig {
    TownConfig town;
    SceneConfig scene;   // scene.seed is derived from town.seed unless set explicitly (non-zero)
    OsmErrorConfig osm;  // osm.seed likewise
    MosaicConfig mosaic;
    double margin_m = 40.0;  // imagery beyond the outermost road surface
    int jpeg_quality = 88;
};

struct TownFiles {
    std::string map_geojson, roads_osm, imagery_tif, world_json;
    double road_length_m = 0;
    int osm_ways = 0;
    double seconds_generate = 0, seconds_render = 0, seconds_write = 0;
};

// Generates the town and writes DIR/map.geojson (ground truth), DIR/roads.osm (simulated OSM), DIR/imagery.tif
// (GeoTIFF in the town's local transverse Mercator) and DIR/world.json (seeds, configuration, counts, timings).
TownFiles write_town(const TownWriteConfig& config, const std::string& dir);

}  // namespace host::world
