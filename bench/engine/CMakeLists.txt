sio_bench(NAME bench_gemm SOURCES bench_gemm.cpp LINKS sio_ops)
