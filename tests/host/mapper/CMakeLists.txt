sio_test(NAME mapper_test
  SOURCES dbscan_test.cpp dbscan_sklearn_test.cpp assignment_test.cpp mapper_test.cpp
  LINKS sio_mapper)
