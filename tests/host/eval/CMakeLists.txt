sio_test(NAME eval_test
  SOURCES map_metrics_test.cpp precision_test.cpp chamfer_test.cpp pixel_test.cpp report_test.cpp real_map_test.cpp
  LINKS sio_eval)
# The lane-graph metrics (GEO, TOPO, routing) on their own line, beside the list above.
target_sources(eval_test PRIVATE lane_graph_test.cpp lane_graph_real_test.cpp)
