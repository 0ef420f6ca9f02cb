# digitus-trajectory: the trajectory generator on the bus (docs/trajectory-node.md). Behaviour in
# the library (unit-tested over the fake bus), main() only wires the command line. The core
# generator is digitus::trajectory (trajectory/); this is its node, digitus::trajectory_node.
add_library(digitus_trajectory_node src/trajectory_node.cpp)
add_library(digitus::trajectory_node ALIAS digitus_trajectory_node)
target_include_directories(digitus_trajectory_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_trajectory_node
  PUBLIC digitus::node_runtime digitus::bus digitus::trajectory
  PRIVATE digitus::warnings)

add_executable(digitus-trajectory src/main.cpp)
target_link_libraries(digitus-trajectory PRIVATE digitus::trajectory_node digitus::warnings)

install(TARGETS digitus_trajectory_node digitus-trajectory EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
