sio_test(NAME lanelet_test
  SOURCES lanelet_test.cpp junction_test.cpp
  LINKS sio_lanelet sio_hdmap sio_osm sio_geo nlohmann_json::nlohmann_json)
