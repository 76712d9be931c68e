sio_test(NAME model_test
  SOURCES config_test.cpp forward_test.cpp safetensors_test.cpp
  LINKS sio_model_spec nlohmann_json::nlohmann_json)
