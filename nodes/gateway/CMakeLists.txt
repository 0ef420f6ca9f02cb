# The PSYONIC Ability Hand's serial protocol and a raw termios port (no bus, no DDS): used by
# the gateway's ability-hand backend and by digitus-hand-emulator (docs/hardware.md).
digitus_add_library(ability_hand
  SOURCES src/ability_hand_codec.cpp src/serial_port.cpp
  PUBLIC digitus::common)

# digitus-gateway: command validation and safety (three pure parts composed by GatewayCore,
# bus-free) + the node wiring.
digitus_add_library(gateway
  SOURCES src/command_validator.cpp src/ownership_tracker.cpp src/finger_fsm.cpp src/gateway_core.cpp
          src/gateway_node.cpp src/ability_hand_backend.cpp
  PUBLIC digitus::bus digitus::node_runtime digitus::common digitus::controller
         digitus::ability_hand)

add_executable(digitus-gateway src/main.cpp)
target_link_libraries(digitus-gateway PRIVATE digitus::gateway digitus::warnings)
install(TARGETS digitus-gateway EXPORT digitusTargets)
