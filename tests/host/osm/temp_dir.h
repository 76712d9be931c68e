#pragma once
// The shared scratch folder (tests/common/temp_dir.h) for the OSM / GeoJSON reader tests.
#include "common/temp_dir.h"

namespace osm_test {

using sio_test::TempDir;

}  // namespace osm_test
