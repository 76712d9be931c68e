sio_bench(NAME bench_gemm SOURCES bench_gemm.cpp LINKS sio_ops)
sio_bench(NAME bench_network SOURCES bench_network.cpp LINKS sio_session nlohmann_json::nlohmann_json)
sio_bench(NAME bench_layers SOURCES bench_layers.cpp LINKS sio_ops)
