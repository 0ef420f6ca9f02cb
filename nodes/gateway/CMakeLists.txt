# digitus-gateway: command validation and safety (GatewayCore, bus-free) + the node wiring.
digitus_add_library(gateway
  SOURCES src/gateway_core.cpp src/gateway_node.cpp
  PUBLIC digitus::bus digitus::node_runtime digitus::common digitus::controller)

add_executable(digitus-gateway src/main.cpp)
target_link_libraries(digitus-gateway PRIVATE digitus::gateway digitus::warnings)
install(TARGETS digitus-gateway EXPORT digitusTargets)
