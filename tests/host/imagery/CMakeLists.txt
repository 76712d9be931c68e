# The tests use GDAL/OGR directly as an independent reference for the library's mapping (tests/ is outside the
# layering rule; the library itself keeps GDAL out of its public headers).
find_package(GDAL CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
sio_test(NAME imagery_test
  SOURCES sampling_test.cpp geotiff_test.cpp plain_image_test.cpp slippy_test.cpp errors_test.cpp
  LINKS sio_imagery GDAL::GDAL opencv_imgproc opencv_imgcodecs)
