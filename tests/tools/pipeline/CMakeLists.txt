# The run folder's own files (batch files, the run lock, run.json as a resume and a merge read it), the road mapper,
# the shard layouts and a plan's scripts.
sio_test(NAME pipeline_test SOURCES bridge_mouth_test.cpp batch_file_test.cpp run_lock_test.cpp manifest_test.cpp road_mapper_test.cpp shards_test.cpp plan_test.cpp LINKS sio_pipeline)
