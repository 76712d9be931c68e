sio_test(NAME tiling_test SOURCES tiling_test.cpp raster_test.cpp producer_test.cpp LINKS sio_tiling)
