# digitus-hand-emulator: a PSYONIC Ability Hand on a pty or a serial device, byte for byte
# (docs/hardware.md). The library is what the backend tests drive in-process over a real pty.
digitus_add_library(hand_emulator
  SOURCES src/hand_emulator.cpp
  PUBLIC digitus::ability_hand digitus::plant_sim)

add_executable(digitus-hand-emulator src/main.cpp)
target_link_libraries(digitus-hand-emulator PRIVATE digitus::hand_emulator digitus::warnings)
install(TARGETS digitus-hand-emulator)
