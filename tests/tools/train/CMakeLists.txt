# Tests of tools/train; built only where LibTorch was found (tools/train defines sio_train_core then).
if(NOT TARGET sio_train_core)
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_test(NAME train_test
  SOURCES model_test.cpp loss_test.cpp data_test.cpp train_test.cpp
  LINKS sio_train_core opencv_core opencv_imgproc opencv_imgcodecs)
target_include_directories(train_test PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_precompile_headers(train_test PRIVATE <torch/torch.h>)

# The engine (Vulkan) against LibTorch on the same weights and tiles.
sio_test(NAME train_parity_test SOURCES parity_test.cpp LINKS sio_train_core sio_session sio_test_vk sio_world)
target_include_directories(train_parity_test PRIVATE "${CMAKE_SOURCE_DIR}/tools/train")
