# engine/ops: one file per op. An op records dispatches into a Recorder; it never allocates, submits or waits.
sio_library(NAME sio_ops
  SOURCES variant.cpp gemm.cpp gemm_kernel.cpp implicit_conv3x3.cpp eltwise.cpp im2col.cpp conv2d.cpp op_util.cpp input_prep.cpp road_tokens.cpp layernorm.cpp attention.cpp patch_embed.cpp half.cpp
  PUBLIC_LINKS sio_vk
  PRIVATE_LINKS Eigen3::Eigen)
