# digitus-launch tests (docs/launch.md). Unit: manifest, supervisor (stand-in processes:
# sleep, a crashing script, a SIGTERM-ignoring script), monitor over the fake bus.
# Integration: the real digitus-launch with stand-ins and digitus-bus-probe writers on a real
# bus, isolated like the bus tests; domain ids 160..189.
digitus_add_catch_test(test_launch
  SOURCES test_launch_manifest.cpp test_launch_supervisor.cpp test_launch_monitor.cpp
  LIBS digitus::launch digitus::bus
  LABELS unit)

if(TARGET digitus-bus-probe AND DIGITUS_WITH_CYCLONEDDS AND DIGITUS_WITH_FASTDDS)
  add_test(NAME launch_standins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 160 standins)
  add_test(NAME launch_sigint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 161 sigint)
  add_test(NAME launch_monitor_bus COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 162 monitor)
  set_tests_properties(launch_standins launch_sigint launch_monitor_bus PROPERTIES
    LABELS integration TIMEOUT 60
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;PROBE=$<TARGET_FILE:digitus-bus-probe>;PLOT_RUN=$<TARGET_FILE:digitus-plot-run>;DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
