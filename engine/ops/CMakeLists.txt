# engine/ops: one file per op. An op records dispatches into a Recorder; it never allocates, submits or waits.
sio_library(NAME sio_ops
  SOURCES variant.cpp gemm.cpp eltwise.cpp
  PUBLIC_LINKS sio_vk)
