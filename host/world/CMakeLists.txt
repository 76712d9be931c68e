# host/world: the synthetic world (scene, aerial renderer, procedural towns, simulated OSM). docs/design/world.md.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_library(NAME sio_world
  SOURCES polyline.cpp scene.cpp scene_marks.cpp scene_surroundings.cpp render.cpp render_objects.cpp sources.cpp town.cpp town_geometry.cpp osm_sim.cpp osm_offsets.cpp lane_roads.cpp mosaic.cpp town_io.cpp dataset.cpp
  PUBLIC_LINKS sio_hdmap sio_geo sio_tiling opencv_core Eigen3::Eigen
  PRIVATE_LINKS sio_imagery opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(sio_world SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
