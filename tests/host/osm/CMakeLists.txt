find_package(BZip2 REQUIRED)
# BZip2 only to write a .osm.bz2 fixture; the test never includes libosmium.
sio_test(NAME osm_test SOURCES osm_test.cpp LINKS sio_osm BZip2::BZip2)
sio_test(NAME geojson_test SOURCES geojson_test.cpp LINKS sio_osm sio_tiling)
