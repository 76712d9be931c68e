# The run folder's own files (batch files, the run lock), the road mapper, the shard layouts and a plan's scripts.
sio_test(NAME pipeline_test SOURCES batch_file_test.cpp run_lock_test.cpp road_mapper_test.cpp shards_test.cpp plan_test.cpp LINKS sio_pipeline)
