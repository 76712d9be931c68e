sio_test(NAME vk_test SOURCES context_test.cpp memory_test.cpp recorder_test.cpp LINKS sio_vk sio_ops sio_test_vk)
