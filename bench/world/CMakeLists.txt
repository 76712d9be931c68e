sio_bench(NAME bench_world SOURCES bench_world.cpp LINKS sio_world sio_hdmap)
sio_bench(NAME bench_lane_roads SOURCES bench_lane_roads.cpp LINKS sio_world sio_hdmap)
