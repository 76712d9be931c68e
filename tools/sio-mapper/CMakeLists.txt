find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# The command line only: options, printing, exit codes. The work is the pipeline library's (tools/pipeline).
add_executable(sio-mapper main.cpp cmd_devices.cpp cmd_run.cpp cmd_eval.cpp cmd_demo.cpp cmd_bench.cpp cmd_debug.cpp
                          cmd_plan.cpp)
target_link_libraries(sio-mapper PRIVATE sio_warnings sio_pipeline sio_vk sio_ops sio_session sio_osm sio_tiling
                                         sio_imagery sio_hdmap sio_mapper sio_eval sio_world CLI11::CLI11
                                         nlohmann_json::nlohmann_json ${OpenCV_LIBS})
