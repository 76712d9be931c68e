# SIO_FUZZ=ON: the fuzz harnesses of tests/fuzz and only the layer libraries they link, every file instrumented
# for libFuzzer's coverage and checked by ASan and UBSan (a UBSan report aborts, so it counts as a crash).
# The harnesses read what users give sio-mapper; the engine's Vulkan side, the shaders and the CLI are not built.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SIO_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
# -O0 -gline-tables-only: the fastest build (the CI machine and ours have 2 cores) with file:line stacks; asserts stay
# on (an assert is a finding).
add_compile_options(-O0 -gline-tables-only -UNDEBUG -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
                    -fsanitize=fuzzer-no-link)
add_link_options(-fsanitize=address,undefined)

# Order: a layer after the layers it links (as engine/CMakeLists.txt and host/ do).
foreach(layer host/geo host/osm host/hdmap host/lanelet host/imagery host/mapper host/tiling engine/reference engine/model)
  add_subdirectory(${layer})
endforeach()
add_subdirectory(tests/fuzz)
