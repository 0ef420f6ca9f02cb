# digitus-gateway: command validation and safety (GatewayCore, bus-free) + the node wiring.
add_library(digitus_gateway src/gateway_core.cpp src/gateway_node.cpp)
add_library(digitus::gateway ALIAS digitus_gateway)
target_include_directories(digitus_gateway PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_gateway
  PUBLIC digitus::bus digitus::node_runtime digitus::common digitus::controller
  PRIVATE digitus::warnings)
install(TARGETS digitus_gateway EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_executable(digitus-gateway src/main.cpp)
target_link_libraries(digitus-gateway PRIVATE digitus::gateway digitus::warnings)
install(TARGETS digitus-gateway EXPORT digitusTargets)
