sio_bench(NAME bench_mapper SOURCES bench_mapper.cpp LINKS sio_mapper)
# Not a benchmark: where a run's map misses its ground truth (crops for docs/benchmarks/mapper.md).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_executable(map_diff map_diff.cpp)
target_link_libraries(map_diff PRIVATE sio_warnings sio_eval sio_hdmap sio_mapper sio_osm sio_tiling ${OpenCV_LIBS})
