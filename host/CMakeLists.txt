# host/: CPU-side libraries (no Vulkan, never includes engine/). Each sub-folder is one layer target.
sio_add_subdirectories()
