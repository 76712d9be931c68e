sio_test(NAME reference_test
  SOURCES conv2d_test.cpp patch_embed_test.cpp gemm_test.cpp norm_test.cpp attention_test.cpp layout_test.cpp parallel_test.cpp
  LINKS sio_reference)
