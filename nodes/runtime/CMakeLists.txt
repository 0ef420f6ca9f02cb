# What every node process shares: the command line (bus flags, --config, --print-config),
# SIGINT/SIGTERM -> stop, a monotonic clock, step-time statistics for NodeStatus.
add_library(digitus_node_runtime src/runtime.cpp)
add_library(digitus::node_runtime ALIAS digitus_node_runtime)
target_include_directories(digitus_node_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_node_runtime
  PUBLIC digitus::bus digitus::common CLI11::CLI11 yaml-cpp
  PRIVATE digitus::warnings)
install(TARGETS digitus_node_runtime EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
