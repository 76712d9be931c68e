find_library(GEOGRAPHICLIB_LIBRARY NAMES Geographic GeographicLib REQUIRED)
sio_library(NAME sio_geo
  SOURCES frame.cpp web_mercator.cpp utm.cpp
  PUBLIC_LINKS Eigen3::Eigen
  PRIVATE_LINKS ${GEOGRAPHICLIB_LIBRARY})
