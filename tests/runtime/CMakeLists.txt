# nodes/runtime: the real-time setting (parsing, the command line, applying it to a thread and
# its children threads).
digitus_add_catch_test(test_realtime
  SOURCES test_realtime.cpp
  LIBS digitus::node_runtime
  LABELS unit)
