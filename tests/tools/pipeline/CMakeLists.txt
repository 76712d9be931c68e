# The run folder's own files: batch files (checksums, every truncation and flipped byte caught) and the run lock.
sio_test(NAME pipeline_test SOURCES batch_file_test.cpp run_lock_test.cpp road_mapper_test.cpp LINKS sio_pipeline)
