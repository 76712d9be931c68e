# CPU references of every SIO-Net op: plain loops, fp32 storage, double accumulation. No Vulkan here.
sio_library(NAME sio_reference
  SOURCES tensor.cpp activation.cpp gemm.cpp conv2d.cpp patch_embed.cpp norm.cpp layernorm.cpp attention.cpp layout.cpp parallel.cpp embed.cpp
          road_tokens.cpp
  PRIVATE_LINKS Threads::Threads)
