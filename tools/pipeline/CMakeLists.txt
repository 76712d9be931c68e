# The pipeline library: the stages of a run (stages.h) and their compositions (pipeline.h), callable without the
# CLI (by sio-mapper, a scheduler's runner, tests). In tools/ because it is where engine/ and host/ meet.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_library(NAME sio_pipeline
  SOURCES config.cpp batch_file.cpp run_folder.cpp stages.cpp road_mapper.cpp pipeline.cpp shards.cpp inputs.cpp lane_source.cpp
          device_options.cpp progress.cpp files.cpp report.cpp
          plan.cpp plan_scripts.cpp
  PUBLIC_LINKS sio_mapper sio_tiling sio_imagery sio_hdmap sio_geo sio_osm sio_vk nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_LINKS sio_ops sio_session sio_model_spec sio_eval sio_lanelet)
target_compile_definitions(sio_pipeline PRIVATE SIO_MODEL_DIR="${CMAKE_SOURCE_DIR}/models")
