# host/osm: OpenStreetMap roads. libosmium (header-only) is used only here; its dependencies link privately.
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(EXPAT REQUIRED)
find_path(OSMIUM_INCLUDE_DIR osmium/version.hpp REQUIRED)
find_path(PROTOZERO_INCLUDE_DIR protozero/version.hpp REQUIRED)
sio_library(NAME sio_osm
  SOURCES reader.cpp tags.cpp graph.cpp geojson.cpp
  PUBLIC_LINKS sio_geo
  PRIVATE_LINKS ZLIB::ZLIB BZip2::BZip2 EXPAT::EXPAT Threads::Threads nlohmann_json::nlohmann_json)
target_include_directories(sio_osm SYSTEM PRIVATE ${OSMIUM_INCLUDE_DIR} ${PROTOZERO_INCLUDE_DIR})
if(SIO_FUZZ)
  # libosmium 2.19's PBF parser calls strncmp(type, nullptr, 0) on a blob header without a type (pbf_input_format.hpp:
  # 196): undefined on paper (strncmp's arguments are declared non-null), harmless (nothing is read), not ours to
  # change. Found by fuzz_osm_pbf; the check stays on everywhere else.
  # Its coordinate parser (osmium/osm/location.hpp: string_to_location_coordinate) multiplies by 10 once per unit of
  # a decimal exponent up to 99999 and only then checks the range: a signed overflow for "1.1654e99" (found by
  # fuzz_osm_xml); the wrapped value is refused by that range check or taken as a wrong coordinate, never a crash.
  set_source_files_properties(reader.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-sanitize=nonnull-attribute;-fno-sanitize=signed-integer-overflow")
endif()
