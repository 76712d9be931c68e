# libFuzzer harnesses, one per reader of outside data (SIO_FUZZ=ON only; cmake/SioFuzz.cmake). Run: tests/fuzz/run.sh.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)

# The readers of tools/pipeline (batch files, run.json, road_lanes.json, --mapper settings) without the rest of the
# pipeline library (which links the Vulkan engine). Exposed as sio_library does: through a symlinked include root.
set(pipeline_dir "${CMAKE_SOURCE_DIR}/tools/pipeline")
add_library(sio_fuzz_pipeline STATIC
  ${pipeline_dir}/batch_file.cpp ${pipeline_dir}/files.cpp ${pipeline_dir}/run_folder.cpp ${pipeline_dir}/config.cpp
  ${pipeline_dir}/shards.cpp)
set(pipeline_root "${CMAKE_BINARY_DIR}/include/sio_fuzz_pipeline")
file(MAKE_DIRECTORY "${pipeline_root}/tools")
if(NOT EXISTS "${pipeline_root}/tools/pipeline")
  file(CREATE_LINK "${pipeline_dir}" "${pipeline_root}/tools/pipeline" SYMBOLIC)
endif()
target_include_directories(sio_fuzz_pipeline PUBLIC "${pipeline_root}")
# host/mapper and host/lanelet: the --mapper and --lanelet settings are checked by their libraries (config.cpp:
# host::mapper::check_config, host::lanelet::check_config).
target_link_libraries(sio_fuzz_pipeline PUBLIC sio_tiling sio_mapper sio_lanelet nlohmann_json::nlohmann_json)

# sio_fuzz(NAME LINKS ... [SOURCE file]): fuzz_NAME from fuzz_NAME.cpp, or from SOURCE.
function(sio_fuzz name)
  cmake_parse_arguments(F "" "SOURCE" "" ${ARGN})
  if(NOT F_SOURCE)
    set(F_SOURCE fuzz_${name}.cpp)
  endif()
  add_executable(fuzz_${name} ${F_SOURCE})
  target_include_directories(fuzz_${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(fuzz_${name} PRIVATE sio_warnings ${F_UNPARSED_ARGUMENTS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

sio_fuzz(safetensors sio_model_spec)
# One harness, two formats: libosmium picks the parser by the file's suffix.
sio_fuzz(osm_xml sio_osm SOURCE fuzz_osm.cpp)
target_compile_definitions(fuzz_osm_xml PRIVATE SIO_FUZZ_OSM_SUFFIX=".osm")
sio_fuzz(osm_pbf sio_osm SOURCE fuzz_osm.cpp)
target_compile_definitions(fuzz_osm_pbf PRIVATE SIO_FUZZ_OSM_SUFFIX=".osm.pbf")
sio_fuzz(geojson_roads sio_osm)
sio_fuzz(geojson_map sio_hdmap)
sio_fuzz(lanelet2 sio_hdmap)
sio_fuzz(opendrive sio_hdmap)
sio_fuzz(apollo sio_hdmap)
sio_fuzz(argoverse sio_hdmap)
sio_fuzz(aerial_lanes sio_hdmap)
sio_fuzz(image sio_imagery ${OpenCV_LIBS})
sio_fuzz(geotiff sio_imagery)
sio_fuzz(run_json sio_fuzz_pipeline)
sio_fuzz(batch_file sio_fuzz_pipeline)
sio_fuzz(road_lanes sio_fuzz_pipeline)
sio_fuzz(config sio_fuzz_pipeline CLI11::CLI11)
