# sio-mapper's mapping of failures to exit codes (tools/sio-mapper/exit_codes.h; the executable itself is not a
# library, so the test includes its folder).
sio_test(NAME exit_codes_test SOURCES exit_codes_test.cpp LINKS sio_pipeline sio_vk)
target_include_directories(exit_codes_test PRIVATE "${CMAKE_SOURCE_DIR}/tools/sio-mapper")
