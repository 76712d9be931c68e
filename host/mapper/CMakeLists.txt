sio_library(NAME sio_mapper
  SOURCES buffer.cpp dbscan.cpp dbscan_grid.cpp parallel.cpp assignment.cpp assignment_sparse.cpp
          lane_points.cpp polyline.cpp mapper.cpp lane_join.cpp lane_fusion.cpp lane_bridge.cpp spatial_index.cpp
  PUBLIC_LINKS Eigen3::Eigen sio_geo
  PRIVATE_LINKS Threads::Threads)
