#pragma once
// The viewer's static web files (the page, its script and style, Leaflet), embedded at build time by
// viewer_web/embed.cmake (tools/pipeline/CMakeLists.txt) so that a run needs nothing outside sio-mapper.
#include <cstddef>

namespace pipeline::viewer_assets {

struct Asset {
    const char* name;  // the path in the run folder, e.g. "viewer/leaflet.js"
    const unsigned char* data;
    size_t size;
};

extern const Asset kAssets[];
extern const size_t kNumAssets;
extern const bool kHaveLeaflet;  // false: libjs-leaflet was absent at build time; the page then says so

}  // namespace pipeline::viewer_assets
