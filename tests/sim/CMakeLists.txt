digitus_add_catch_test(test_sim
  SOURCES test_closed_loop.cpp
  LIBS digitus::sim
  LABELS unit)

# The real tool as a user runs it: a separate process writing real files.
add_test(NAME digitus-sim:seed-ramp-cli
         COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:digitus-sim> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_sim_cli.cmake)
set_tests_properties(digitus-sim:seed-ramp-cli PROPERTIES LABELS integration)
