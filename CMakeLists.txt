cmake_minimum_required(VERSION 3.25)
project(sio_mapper VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SIO_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SIO_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(SIO_WERROR "Treat warnings as errors" OFF)
# Only the libFuzzer harnesses of the readers (tests/fuzz) and the libraries they need, built with clang,
# ASan and UBSan; nothing else (no shaders, no Vulkan engine, no CLI). cmake/SioFuzz.cmake.
option(SIO_FUZZ "Build only the fuzz harnesses (clang; tests/fuzz/run.sh)" OFF)

# Warnings for the project's own code only (third-party headers come in as SYSTEM).
add_library(sio_warnings INTERFACE)
target_compile_options(sio_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
if(SIO_WERROR)
  target_compile_options(sio_warnings INTERFACE -Werror)
endif()

# Where the read-only real data lives (tests skip with a message when it is absent).
set(SIO_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The project's ../shared folder")

find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)

include(cmake/SioHelpers.cmake)

if(SIO_FUZZ)
  include(cmake/SioFuzz.cmake)
  return()
endif()

add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(host)
add_subdirectory(tools)
if(SIO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(SIO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
