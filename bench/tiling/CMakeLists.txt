sio_bench(NAME bench_tiling SOURCES bench_tiling.cpp LINKS sio_tiling)
