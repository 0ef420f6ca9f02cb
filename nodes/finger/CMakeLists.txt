# digitus-finger: per-finger controller node (docs/finger-node.md). Behaviour in the library
# (unit-tested over the fake bus), main() only wires the command line.
add_library(digitus_finger
  src/finger_channel.cpp
  src/finger_node.cpp)
add_library(digitus::finger ALIAS digitus_finger)
target_include_directories(digitus_finger PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_finger
  PUBLIC digitus::node_runtime digitus::bus digitus::controller digitus::trajectory
  PRIVATE digitus::warnings)

add_executable(digitus-finger src/main.cpp)
target_link_libraries(digitus-finger PRIVATE digitus::finger digitus::warnings)

install(TARGETS digitus_finger digitus-finger EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
