# Metrics of constructed maps and lane images against ground truth (pure: no file I/O). docs/METRICS.md.
sio_library(NAME sio_eval
  SOURCES edges.cpp anchored.cpp map_metrics.cpp chamfer.cpp pixel.cpp report.cpp
    lane_graph.cpp lane_graph_match.cpp lane_graph_route.cpp
  PUBLIC_LINKS sio_hdmap Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_LINKS sio_mapper)
