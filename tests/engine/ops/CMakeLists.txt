sio_test(NAME ops_test SOURCES gemm_test.cpp eltwise_test.cpp conv2d_test.cpp layernorm_test.cpp attention_test.cpp
                          road_tokens_test.cpp patch_embed_test.cpp input_prep_test.cpp implicit_conv3x3_test.cpp LINKS sio_ops sio_reference sio_test_vk)
