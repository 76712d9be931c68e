#pragma once
// The real HD maps of ../shared/data/hdmaps by short name, and loading any HD map file by its kind.
#include <string>
#include <vector>

#include "host/hdmap/map.h"

namespace host::world {

// By suffix: .osm (Lanelet2), .xodr (OpenDRIVE), .txt (Apollo base_map), .geojson (ours), .json (Argoverse 2
// log map, or ours when the file name does not name an AV2 city). Throws hdmap::Error or world::Error.
hdmap::Map load_hd_map(const std::string& path);

struct NamedMap {
    std::string name;  // e.g. "karlsruhe", "argoverse-PIT"
    std::string path;
};
// "karlsruhe", "argoverse" (all three AV2 logs), "argoverse-PIT" / "-ATX" / "-MIA", "apollo", "opendrive":
// the files under hdmaps_dir (../shared/data/hdmaps). Throws Error for an unknown name or a missing file.
std::vector<NamedMap> named_maps(const std::string& name, const std::string& hdmaps_dir);

}  // namespace host::world
