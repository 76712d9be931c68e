# host/lanelet: lanelets (lanes, directions, junctions, successors) from lane lines and OSM roads; their scoring
# against a true lane map. Pure: no file I/O. docs/design/lanelet.md.
sio_library(NAME sio_lanelet
  SOURCES network.cpp tracks.cpp sections.cpp cuts.cpp junctions.cpp build.cpp lane_graph.cpp score.cpp geometry.cpp
  PUBLIC_LINKS sio_hdmap sio_osm sio_geo Eigen3::Eigen
  PRIVATE_LINKS nlohmann_json::nlohmann_json)
