# SIO-Net as data (config, parameter list, safetensors weights) and its CPU reference forward. No Vulkan:
# the Vulkan session is a separate target that links this one.
sio_library(NAME sio_model_spec
  SOURCES config.cpp config_json.cpp params.cpp safetensors.cpp weights.cpp forward.cpp
  PUBLIC_LINKS sio_reference
  PRIVATE_LINKS nlohmann_json::nlohmann_json)
