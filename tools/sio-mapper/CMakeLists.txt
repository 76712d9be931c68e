find_package(CLI11 REQUIRED)
add_executable(sio-mapper main.cpp cmd_devices.cpp)
target_link_libraries(sio-mapper PRIVATE sio_warnings sio_vk sio_ops CLI11::CLI11)
target_include_directories(sio-mapper PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
