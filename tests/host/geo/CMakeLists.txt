sio_test(NAME geo_test SOURCES geo_test.cpp LINKS sio_geo)
