#pragma once
// Readers of real HD map formats into host::hdmap::Map, and the project's own exports.
// Conventions (docs/design/hdmap.md "Readers"): every reader converts its source coordinates to WGS84 and then
// to the local frame of ReadOptions::origin (default: the centre of the map's WGS84 bounding box), so all maps
// share one model whatever their source CRS. Failures throw hdmap::Error with a one-line message that names
// the file; with ReadOptions::lenient, recoverable problems (an unknown lane reference, a degenerate
// polyline) are collected in Map::problems instead and the rest of the map is kept.
#include <iosfwd>
#include <optional>
#include <string>

#include "host/geo/geo.h"
#include "host/hdmap/map.h"

namespace host::hdmap {

struct ReadOptions {
    std::optional<geo::LatLon> origin;  // the local frame's origin; default: bbox centre of the map
    bool lenient = false;               // collect recoverable problems instead of throwing
};

// Argoverse 2 city codes and their origins (av2-api src/av2/geometry/utm.py).
struct Av2City {
    std::string code;  // "PIT", "ATX", "MIA", "DTW", "PAO", "WDC"
    geo::LatLon origin;
    int utm_zone = 0;  // northern hemisphere
};
// The city of a log map file from its name ("..._PIT_..." / "...__ATX.json"); nullopt if none matches.
std::optional<Av2City> av2_city_from_filename(const std::string& path);
std::optional<Av2City> av2_city(const std::string& code);

// Argoverse 2 log map JSON. city: nullopt -> from the file name (an Error if that fails).
// Lane segments of lane_type VEHICLE and BIKE become lanes; boundaries shared by neighbours are merged.
Map read_argoverse2(const std::string& path, const std::optional<Av2City>& city = std::nullopt,
                    const ReadOptions& opt = {});

// Lanelet2 OSM XML: the left/right ways of every type=lanelet relation, plus painted lines (line_thin,
// line_thick) that no lanelet references. Successors are derived from shared end nodes, each lanelet's bounds
// turned into its driving direction as Lanelet2's loader turns them (geometry::align); `sio:intersection=yes`
// sets Lane::is_intersection.
Map read_lanelet2(const std::string& path, const ReadOptions& opt = {});

// Apollo base_map.txt (protobuf text format, UTM from header.projection.proj).
Map read_apollo(const std::string& path, const ReadOptions& opt = {});

// OpenDRIVE 1.4-1.6 .xodr (host/hdmap/opendrive_geometry.h evaluates the reference lines).
struct OpenDriveOptions {
    ReadOptions read;
    double max_step_m = 0.5;  // longest sampling step along s of every border
};
Map read_opendrive(const std::string& path, const OpenDriveOptions& opt = {});

// The project's GeoJSON (RFC 7946, lon/lat WGS84); schema in docs/design/hdmap.md "GeoJSON".
Map read_geojson(const std::string& path, const ReadOptions& opt = {});
void write_geojson(const Map& map, const std::string& path);
std::string to_geojson(const Map& map);
// The same text written to `out` as it is made; throws Error before writing anything when a boundary has fewer
// than 2 points.
void write_geojson(const Map& map, std::ostream& out);
Map from_geojson(const std::string& text, const std::string& name_for_messages, const ReadOptions& opt = {});

// Lanelet2 OSM XML export: tags in docs/design/hdmap.md "Lanelet2 writer" (plus `sio:intersection=yes` on the
// relations of intersection lanes, docs/design/lanelet.md); reads back with read_lanelet2.
void write_lanelet2(const Map& map, const std::string& path);
std::string to_lanelet2(const Map& map);
// The same text written to `out` as it is made (a region's map.osm need not be held whole); throws Error before
// writing anything when a boundary has fewer than 2 points.
void write_lanelet2(const Map& map, std::ostream& out);

// Reads a whole file; an Error naming it if it cannot be read.
std::string read_text_file(const std::string& path);

}  // namespace host::hdmap
