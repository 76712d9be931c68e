# HD map model, readers/writers (host/hdmap/io.h) and lane labels (host/hdmap/rasterize.h).
find_package(EXPAT REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
sio_library(NAME sio_hdmap
  SOURCES map.cpp detail.cpp xml.cpp pbtxt.cpp argoverse.cpp lanelet2.cpp geojson.cpp apollo.cpp
    opendrive.cpp opendrive_geometry.cpp rasterize.cpp aerial_lanes.cpp reach.cpp
  PUBLIC_LINKS sio_geo Eigen3::Eigen opencv_core
  PRIVATE_LINKS nlohmann_json::nlohmann_json EXPAT::EXPAT opencv_imgproc)
