# digitus-trajectory: the trajectory generator on the bus (docs/trajectory-node.md). Behaviour in
# the library (unit-tested over the fake bus), main() only wires the command line. The core
# generator is digitus::trajectory (trajectory/); this is its node, digitus::trajectory_node.
digitus_add_library(trajectory_node
  SOURCES src/trajectory_node.cpp
  PUBLIC digitus::node_runtime digitus::bus digitus::trajectory)

add_executable(digitus-trajectory src/main.cpp)
target_link_libraries(digitus-trajectory PRIVATE digitus::trajectory_node digitus::warnings)

install(TARGETS digitus-trajectory EXPORT digitusTargets)
