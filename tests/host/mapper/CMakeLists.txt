sio_test(NAME mapper_test
  SOURCES dbscan_test.cpp dbscan_sklearn_test.cpp assignment_test.cpp mapper_test.cpp spatial_index_test.cpp
          lane_fusion_test.cpp polyline_test.cpp
  LINKS sio_mapper)
# Real lane points (the Karlsruhe map's ground-truth lane images) need host/hdmap to be drawn.
sio_test(NAME mapper_real_test SOURCES dbscan_real_test.cpp LINKS sio_mapper sio_hdmap)
