# The exit-code rule and the error style of every tool and node (README "Exit codes").
if(TARGET digitus-gateway AND TARGET digitus-sim AND TARGET digitus-ident AND TARGET digitus-topic
   AND TARGET digitus-emg-source AND TARGET digitus-intent)
  add_test(NAME cli_exit_codes
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_exit_codes.sh ${CMAKE_BINARY_DIR})
  set_tests_properties(cli_exit_codes PROPERTIES LABELS "cli" TIMEOUT 300)
endif()
