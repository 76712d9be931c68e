#pragma once
// Road centre lines from GeoJSON (SpaceNet road labels, OSM extracts converted to GeoJSON), read into the same
// RoadSet the OSM reader produces, so tiling and masks work unchanged. See docs/design/inputs-osm-tiling.md
// "Roads from GeoJSON".
#include "host/osm/osm.h"

#include <string>

namespace host::osm {

// Reads a GeoJSON FeatureCollection (or one Feature) of LineString / MultiLineString features in WGS84
// (RFC 7946 lon/lat; a legacy "crs" member must name CRS84 or EPSG:4326). Each LineString (each part of a
// MultiLineString) becomes one Road.
//
// Properties are read as OSM tags with parse_road_tags' rules (highway, name, lanes, lanes:forward,
// lanes:backward, oneway, width, junction, area); SpaceNet's road_type (1..7), lane_number and one_way_ty stand
// in for highway, lanes and oneway when those are absent. A property that is null, "" or "None" is absent.
// A feature naming no class at all is kept as highway "road" (OSM's unknown class); otherwise the class must be
// in options.highway_classes. Other geometry types (points, polygons, null) are skipped.
//
// Road::way_id: the "id" / "@id" / "osm_id" property or the Feature's id ("way/123" or 123), else SpaceNet's
// road_id, else the feature's 1-based position. Node ids are made up: one per distinct coordinate pair in the
// file, so lines that share an exact vertex share a node and the road graph joins them there.
//
// Throws Error (one line, starting with the file name) for a missing or unreadable file, invalid JSON, a
// document that is no FeatureCollection, a non-WGS84 crs, and a file with no kept roads; in strict mode
// (the default) also for malformed coordinates or property values, which ReadOptions::lenient collects as
// Problems instead (the feature skipped, or the value treated as absent).
RoadSet read_geojson_roads(const std::string& path, const ReadOptions& options = {});

// Reads roads from any supported file by its suffix: .geojson or .json with read_geojson_roads, everything else
// (.osm, .osm.pbf, .osm.bz2, .osm.gz) with read_roads.
RoadSet read_any_roads(const std::string& path, const ReadOptions& options = {});

}  // namespace host::osm
