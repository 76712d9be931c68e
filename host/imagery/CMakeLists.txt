# host/imagery: the only place that uses GDAL (GeoTIFF, CRSs); OpenCV decodes and resamples.
find_package(GDAL CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_library(NAME sio_imagery
  SOURCES grid.cpp sampling.cpp georef.cpp image_io.cpp geotiff.cpp plain_image.cpp slippy.cpp tile_writer.cpp geotiff_writer.cpp
  PUBLIC_LINKS sio_geo opencv_core
  PRIVATE_LINKS GDAL::GDAL opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
