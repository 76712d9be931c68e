sio_add_subdirectories()
