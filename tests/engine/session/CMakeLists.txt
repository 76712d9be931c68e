sio_test(NAME session_test SOURCES session_test.cpp LINKS sio_session sio_test_vk)
