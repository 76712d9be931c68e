# engine/vk: the only code that includes Vulkan headers. Device, memory, kernels (pipelines), recording.
sio_library(NAME sio_vk
  SOURCES error.cpp context.cpp device_select.cpp memory.cpp kernel.cpp recorder.cpp
  PUBLIC_LINKS Vulkan::Vulkan sio_shaders
  PRIVATE_LINKS Threads::Threads)
