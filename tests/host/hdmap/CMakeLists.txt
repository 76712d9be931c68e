sio_test(NAME hdmap_test
  SOURCES map_test.cpp readers_test.cpp writers_test.cpp opendrive_test.cpp rasterize_test.cpp aerial_lanes_test.cpp reach_test.cpp
  LINKS sio_hdmap nlohmann_json::nlohmann_json opencv_core)

# A viewer for the aerial-lanes label derivation (not a test: it writes a picture).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(hdmap_aerial_overlay aerial_overlay.cpp)
target_link_libraries(hdmap_aerial_overlay PRIVATE sio_warnings sio_hdmap opencv_imgproc opencv_imgcodecs)
