# Tests mirror the source tree: tests/engine/<layer>, tests/host/<layer>, tests/tools; tests/common holds what
# several suites share ("common/temp_dir.h").
include_directories("${CMAKE_CURRENT_SOURCE_DIR}")
add_subdirectory(engine)
add_subdirectory(host)
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt")
  add_subdirectory(tools)
endif()

# Layering: the include rules of STYLE.md that link visibility alone cannot enforce (system headers such as
# vulkan/vulkan.h or GeographicLib sit on the default include path).
add_test(NAME layering COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh" "${CMAKE_SOURCE_DIR}")
# The layering check's self-test: it fails on each kind of violating include, on a missing folder and on a grep
# error, so the check above cannot pass by accident.
add_test(NAME layering_self_test COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_layering_test.sh"
                                         "${CMAKE_CURRENT_SOURCE_DIR}/check_layering.sh")

# Layout: every tracked .cpp/.h as .clang-format makes it (docs/STYLE.md "Layout"); a skip without clang-format-14.
add_test(NAME format COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_format.sh" "${CMAKE_SOURCE_DIR}")
set_tests_properties(format PROPERTIES SKIP_RETURN_CODE 77)
