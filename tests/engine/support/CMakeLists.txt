# The Vulkan context shared by the tests of one test binary, and the validation check at its end.
add_library(sio_test_vk STATIC vk_env.cpp)
target_link_libraries(sio_test_vk PUBLIC sio_vk GTest::gtest PRIVATE sio_warnings)
target_include_directories(sio_test_vk PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
