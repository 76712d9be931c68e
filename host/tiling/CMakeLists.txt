# host/tiling: road sampling, tile placement, road-shape fit, road masks, crops and the tile batch producer.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
sio_library(NAME sio_tiling
  SOURCES road_network.cpp tiles.cpp raster.cpp producer.cpp
  PUBLIC_LINKS sio_geo sio_osm opencv_core Eigen3::Eigen
  PRIVATE_LINKS opencv_imgproc Threads::Threads)
target_include_directories(sio_tiling SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
