# tools/train: sio-train, the LibTorch trainer of SIO-Net (docs/design/training.md). Optional: without
# LibTorch (Debian: apt-get install libtorch-dev) the rest of the project builds and this folder is skipped.
# LibTorch may be included only here (tests/check_layering.sh).
# GLOBAL: the tests in tests/tools/train link the imported torch targets too.
find_package(Torch QUIET GLOBAL)
if(NOT Torch_FOUND)
  message(STATUS "tools/train: LibTorch not found (apt-get install libtorch-dev); sio-train is not built")
  return()
endif()
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)

sio_library(NAME sio_train_core
  SOURCES model.cpp weights_io.cpp runtime.cpp bench.cpp loss.cpp metrics.cpp dataset.cpp augment.cpp loader.cpp
          synthetic.cpp checkpoint.cpp trainer.cpp show.cpp
  PUBLIC_LINKS sio_model_spec torch Threads::Threads
  PRIVATE_LINKS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
# torch/torch.h costs ~30 s of parsing per file; parse it once.
target_precompile_headers(sio_train_core PRIVATE <torch/torch.h>)

add_executable(sio-train main.cpp commands.cpp)
target_link_libraries(sio-train PRIVATE sio_warnings sio_train_core CLI11::CLI11 nlohmann_json::nlohmann_json)
