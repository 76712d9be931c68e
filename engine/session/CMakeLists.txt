# engine/session: SIO-Net on a Vulkan device. Weights uploaded once, activations planned once for the largest
# batch, the whole forward recorded in one command buffer per (slot, batch size) and replayed.
sio_library(NAME sio_session
  SOURCES session.cpp network.cpp network_record.cpp
  PUBLIC_LINKS sio_ops sio_model_spec)
