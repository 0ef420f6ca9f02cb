# What every node process shares: the command line (bus flags, --config, --print-config),
# SIGINT/SIGTERM -> stop, the real-time setting, a monotonic clock, step-time statistics for
# NodeStatus, the flight recorder, and the log sink (output the loop never waits for).
digitus_add_library(node_runtime
  SOURCES src/runtime.cpp src/realtime.cpp src/executor.cpp src/flight_recorder.cpp
          src/log_sink.cpp src/stall_watch.cpp
  PUBLIC digitus::bus digitus::common CLI11::CLI11 yaml-cpp)
