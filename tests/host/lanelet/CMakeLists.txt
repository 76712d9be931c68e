sio_test(NAME lanelet_test
  SOURCES lanelet_test.cpp junction_test.cpp export_test.cpp score_test.cpp
  LINKS sio_lanelet sio_hdmap sio_osm sio_geo nlohmann_json::nlohmann_json)

# Scored against the procedural towns (host/world) and the real maps of ../shared/data/hdmaps.
sio_test(NAME lanelet_eval_test
  SOURCES town_test.cpp real_maps_test.cpp
  LINKS sio_lanelet sio_world sio_hdmap sio_osm sio_tiling sio_geo)
