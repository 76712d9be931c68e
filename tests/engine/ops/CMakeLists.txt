sio_test(NAME ops_test SOURCES gemm_test.cpp eltwise_test.cpp conv_test.cpp transformer_ops_test.cpp LINKS sio_ops sio_reference sio_test_vk)
