sio_bench(NAME bench_mapper SOURCES bench_mapper.cpp LINKS sio_mapper)
