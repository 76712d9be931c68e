# engine/ops: one file per op. An op records dispatches into a Recorder; it never allocates, submits or waits.
sio_library(NAME sio_ops
  SOURCES variant.cpp gemm.cpp eltwise.cpp im2col.cpp conv2d.cpp transformer_ops.cpp half.cpp
  PUBLIC_LINKS sio_vk
  PRIVATE_LINKS Eigen3::Eigen)
