# tools/: the command-line programs; the only place where engine/ and host/ meet.
sio_add_subdirectories()
