# digitus-finger: per-finger controller node (docs/finger-node.md). Behaviour in the library
# (unit-tested over the fake bus), main() only wires the command line.
digitus_add_library(finger
  SOURCES
    src/finger_channel.cpp
    src/finger_node.cpp
    src/model_reload.cpp
  PUBLIC digitus::node_runtime digitus::bus digitus::controller digitus::trajectory)

add_executable(digitus-finger src/main.cpp)
target_link_libraries(digitus-finger PRIVATE digitus::finger digitus::warnings)

install(TARGETS digitus-finger EXPORT digitusTargets)
