sio_bench(NAME bench_world SOURCES bench_world.cpp LINKS sio_world sio_hdmap)
