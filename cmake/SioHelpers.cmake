# Adds every immediate sub-folder of the current source dir that has a CMakeLists.txt,
# so that a new library or test folder plugs in without editing a shared list.
function(sio_add_subdirectories)
  file(GLOB children LIST_DIRECTORIES true RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/*")
  list(SORT children)
  foreach(child IN LISTS children)
    if(IS_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/${child}" AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt")
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

# sio_library(NAME sio_geo SOURCES a.cpp ... PUBLIC_LINKS ... PRIVATE_LINKS ...)
# A layer library. Code includes its headers by their path from the repository root ("host/geo/frame.h"),
# but the repository root is never an include directory: each library exposes only its own folder, through a
# symlink under build/include/<target>/, so an include of a layer that is not linked fails to build.
function(sio_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;PUBLIC_LINKS;PRIVATE_LINKS" ${ARGN})
  add_library(${A_NAME} STATIC ${A_SOURCES})
  file(RELATIVE_PATH rel "${CMAKE_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}")
  get_filename_component(rel_parent "${rel}" DIRECTORY)
  get_filename_component(rel_name "${rel}" NAME)
  set(root "${CMAKE_BINARY_DIR}/include/${A_NAME}")
  file(MAKE_DIRECTORY "${root}/${rel_parent}")
  if(NOT EXISTS "${root}/${rel}")
    file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}" "${root}/${rel}" SYMBOLIC)
  endif()
  target_include_directories(${A_NAME} PUBLIC "${root}")
  target_link_libraries(${A_NAME} PUBLIC ${A_PUBLIC_LINKS} PRIVATE sio_warnings ${A_PRIVATE_LINKS})
  set_target_properties(${A_NAME} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# sio_test(NAME test_name SOURCES ... LINKS ...): one GoogleTest executable, discovered by CTest.
function(sio_test)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LINKS;LABELS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE sio_warnings GTest::gtest GTest::gtest_main ${A_LINKS})
  target_compile_definitions(${A_NAME} PRIVATE SIO_SHARED_DIR="${SIO_SHARED_DIR}"
                                               SIO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${A_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${A_LABELS}")
endfunction()

# sio_bench(NAME bench_name SOURCES ... LINKS ...): one Google Benchmark program.
function(sio_bench)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LINKS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  target_link_libraries(${A_NAME} PRIVATE sio_warnings benchmark::benchmark ${A_LINKS})
  target_compile_definitions(${A_NAME} PRIVATE SIO_SHARED_DIR="${SIO_SHARED_DIR}"
                                               SIO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()
