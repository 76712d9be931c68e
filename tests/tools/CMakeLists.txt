# End-to-end checks of the sio-mapper command: exit codes and one-line errors.
add_test(NAME cli_devices COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_devices_test.sh" "$<TARGET_FILE:sio-mapper>")
add_test(NAME cli_run_bad_input COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/cli_run_test.sh" "$<TARGET_FILE:sio-mapper>" "${SIO_SHARED_DIR}")
