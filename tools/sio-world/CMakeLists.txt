# sio-world: the synthetic world on the command line (towns, datasets, rendered tiles). docs/design/world.md.
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(sio-world main.cpp cmd_render.cpp cmd_town.cpp cmd_dataset.cpp cmd_osm_offsets.cpp)
target_link_libraries(sio-world PRIVATE sio_warnings sio_world sio_hdmap sio_osm CLI11::CLI11 opencv_imgcodecs opencv_imgproc
  nlohmann_json::nlohmann_json)
target_include_directories(sio-world PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(sio-world PRIVATE SIO_DEFAULT_DATA_DIR="${SIO_SHARED_DIR}/data")
