sio_test(NAME eval_test
  SOURCES map_metrics_test.cpp precision_test.cpp chamfer_test.cpp pixel_test.cpp report_test.cpp real_map_test.cpp
  LINKS sio_eval)
