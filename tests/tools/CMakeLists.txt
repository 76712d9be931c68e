# End-to-end checks of the sio-mapper command: exit codes and one-line errors. A script exits 77 when it cannot run
# here (../shared/data absent), which CTest reports as a skip, never as a pass.
add_test(NAME cli_devices COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_devices_test.sh" "$<TARGET_FILE:sio-mapper>")
add_test(NAME cli_run_bad_input COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_run_test.sh" "$<TARGET_FILE:sio-mapper>" "${SIO_SHARED_DIR}")
add_test(NAME cli_geojson_inputs COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_inputs_test.sh" "$<TARGET_FILE:sio-mapper>" "${SIO_SHARED_DIR}")
set_tests_properties(cli_run_bad_input cli_geojson_inputs PROPERTIES SKIP_RETURN_CODE 77)
# Those two exit 77 without the data (a skip, not a pass).
add_test(NAME cli_skips_are_skips COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_skip_test.sh" "$<TARGET_FILE:sio-mapper>")
add_test(NAME cli_shards COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_shard_test.sh" "$<TARGET_FILE:sio-mapper>")
# sio-mapper plan: the plan's local runner (one shard failing once) merges to a single run's map; bad options.
add_test(NAME cli_plan COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_test.sh" "$<TARGET_FILE:sio-mapper>")
set_tests_properties(cli_plan PROPERTIES TIMEOUT 600)
# The same plan submitted to a one-node Slurm cluster started by the test (munge, slurmctld, slurmd as root); a
# task fails once and is requeued. Exits 77 (a skip) only without root; daemons that do not start fail it.
add_test(NAME cli_slurm COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_slurm_test.sh" "$<TARGET_FILE:sio-mapper>")
set_tests_properties(cli_slurm PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
add_executable(make_random_weights make_random_weights.cpp)
target_link_libraries(make_random_weights PRIVATE sio_warnings sio_model_spec)
add_test(NAME cli_demo_and_resume COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_resume_test.sh" "$<TARGET_FILE:sio-mapper>" "$<TARGET_FILE:make_random_weights>")
set_tests_properties(cli_demo_and_resume PROPERTIES TIMEOUT 900)
# A run folder heals (bad batch files recomputed) and is locked against a second run.
add_test(NAME cli_heal COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_heal_test.sh" "$<TARGET_FILE:sio-mapper>")
set_tests_properties(cli_heal PROPERTIES TIMEOUT 900)
# Imagery that fails mid-run: exit 3 naming the file and block, the folder resumes once the file is whole.
add_test(NAME cli_imagery_mid_read COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_imagery_test.sh" "$<TARGET_FILE:sio-mapper>")
# The run folder's map viewer in headless Chromium (exits 77 without Chromium).
add_test(NAME cli_viewer COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_viewer_test.sh" "$<TARGET_FILE:sio-mapper>" "${SIO_SHARED_DIR}")
set_tests_properties(cli_viewer PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# tools/pipeline's run-folder files (batch files, the run lock).
add_subdirectory(pipeline)
# sio-mapper's exit codes.
add_subdirectory(sio-mapper)
# tools/train's tests (built only where LibTorch is installed).
add_subdirectory(train)
