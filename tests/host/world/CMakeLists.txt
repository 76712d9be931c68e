find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_test(NAME world_test
  SOURCES render_test.cpp town_test.cpp osm_sim_test.cpp dataset_test.cpp
  LINKS sio_world sio_hdmap sio_osm sio_imagery sio_geo opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_sources(world_test PRIVATE osm_offsets_test.cpp box_grid_test.cpp)
