#pragma once
// Internal to host/osm: what the OSM and GeoJSON road readers share about their error messages.
#include <algorithm>
#include <sstream>
#include <string>

#include "host/osm/osm.h"

namespace host::osm::detail {

// A library message folded onto one line (errors are one line that starts with the file name).
inline std::string one_line(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    std::replace(s.begin(), s.end(), '\r', ' ');
    return s;
}

// Throws Error "<path>: no <what> of the kept highway classes [inside the area filter]" for an empty result.
inline void require_roads(const RoadSet& out, const std::string& path, const std::string& what,
                          const ReadOptions& options) {
    if (!out.roads.empty()) return;
    std::ostringstream os;
    os << path << ": no " << what << " of the kept highway classes";
    if (options.bbox || options.polygon) os << " inside the area filter";
    throw Error(os.str());
}

}  // namespace host::osm::detail
