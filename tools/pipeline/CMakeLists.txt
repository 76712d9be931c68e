# The pipeline library: the stages of a run (stages.h) and their compositions (pipeline.h), callable without the
# CLI (by sio-mapper, a scheduler's runner, tests). In tools/ because it is where engine/ and host/ meet.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_library(NAME sio_pipeline
  SOURCES config.cpp batch_file.cpp run_folder.cpp stages.cpp road_mapper.cpp pipeline.cpp shards.cpp inputs.cpp lane_source.cpp
          device_options.cpp progress.cpp files.cpp report.cpp viewer.cpp
          ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
          plan.cpp plan_scripts.cpp
  PUBLIC_LINKS sio_mapper sio_lanelet sio_tiling sio_imagery sio_hdmap sio_geo sio_osm sio_vk nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_LINKS sio_ops sio_session sio_model_spec sio_eval)
target_compile_definitions(sio_pipeline PRIVATE SIO_MODEL_DIR="${CMAKE_SOURCE_DIR}/models")

# The viewer's web files, embedded at build time (viewer_assets.h): Leaflet from Debian's libjs-leaflet (never
# downloaded), the page, its script and style. Without libjs-leaflet the build still works; the page says why it
# cannot show the map.
find_path(SIO_LEAFLET_DIR leaflet.min.js PATHS /usr/share/javascript/leaflet NO_DEFAULT_PATH)
set(web "${CMAKE_CURRENT_SOURCE_DIR}/viewer_web")
set(viewer_assets "index.html=${web}/index.html|viewer/viewer.js=${web}/viewer.js|viewer/viewer.css=${web}/viewer.css")
set(viewer_deps "${web}/index.html" "${web}/viewer.js" "${web}/viewer.css" "${web}/embed.cmake")
set(have_leaflet 0)
if(SIO_LEAFLET_DIR)
  set(have_leaflet 1)
  string(APPEND viewer_assets "|viewer/leaflet.js=${SIO_LEAFLET_DIR}/leaflet.min.js|viewer/leaflet.css=${SIO_LEAFLET_DIR}/leaflet.css")
  list(APPEND viewer_deps "${SIO_LEAFLET_DIR}/leaflet.min.js" "${SIO_LEAFLET_DIR}/leaflet.css")
  foreach(img layers.png layers-2x.png marker-icon.png marker-icon-2x.png marker-shadow.png)
    string(APPEND viewer_assets "|viewer/images/${img}=${SIO_LEAFLET_DIR}/images/${img}")
    list(APPEND viewer_deps "${SIO_LEAFLET_DIR}/images/${img}")
  endforeach()
else()
  message(WARNING "libjs-leaflet not found (/usr/share/javascript/leaflet): run folders get a viewer page without a map; tools/setup-debian.sh installs it")
endif()
add_custom_command(OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp"
  COMMAND "${CMAKE_COMMAND}" "-DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp" "-DASSETS=${viewer_assets}"
          "-DHAVE_LEAFLET=${have_leaflet}" -P "${web}/embed.cmake"
  DEPENDS ${viewer_deps}
  COMMENT "Embedding the viewer's web files" VERBATIM)
