# The run folder's own files: batch files (checksums, every truncation and flipped byte caught).
sio_test(NAME pipeline_test SOURCES batch_file_test.cpp LINKS sio_pipeline)
