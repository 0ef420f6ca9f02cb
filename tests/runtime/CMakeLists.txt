# nodes/runtime: the real-time setting (parsing, the command line, applying it to a thread and
# the threads it creates), the executor, and the flight recorder (docs/launch.md, "Incidents
# (flight recorder)").
digitus_add_catch_test(test_realtime
  SOURCES test_realtime.cpp
  LIBS digitus::node_runtime
  LABELS unit)

digitus_add_catch_test(test_flight_recorder
  SOURCES test_flight_recorder.cpp
  LIBS digitus::node_runtime nlohmann_json::nlohmann_json digitus_test_support
  LABELS unit)

# Its own executable: it replaces malloc to count allocations.
digitus_add_catch_test(test_flight_recorder_no_alloc
  SOURCES test_flight_recorder_no_alloc.cpp
  LIBS digitus_test_alloc digitus::node_runtime
  LABELS unit)

digitus_add_catch_test(test_executor
  SOURCES test_executor.cpp
  LIBS digitus::node_runtime digitus_test_support
  LABELS unit)

# The log sink: real pipes and files as its readers (a write that waited would hang the test).
digitus_add_catch_test(test_log_sink
  SOURCES test_log_sink.cpp
  LIBS digitus::node_runtime
  LABELS unit)

# The stall watch's live view (the gateway's CPU watch): real threads at SCHED_FIFO 99 on the
# machine's CPUs; skipped with the reason where that is not permitted or there is one CPU.
digitus_add_catch_test(test_stall_watch
  SOURCES test_stall_watch.cpp
  LIBS digitus::node_runtime
  LABELS unit)
