find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(sio-mapper main.cpp cmd_devices.cpp cmd_run.cpp cmd_eval.cpp cmd_demo.cpp cmd_bench.cpp cmd_debug.cpp pipeline.cpp shards.cpp inputs.cpp lane_source.cpp progress.cpp files.cpp report.cpp device_options.cpp)
target_link_libraries(sio-mapper PRIVATE sio_warnings sio_vk sio_ops sio_session sio_osm sio_tiling sio_imagery sio_hdmap
                                         sio_mapper sio_eval sio_world CLI11::CLI11 nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(sio-mapper PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(sio-mapper PRIVATE SIO_MODEL_DIR="${CMAKE_SOURCE_DIR}/models")
