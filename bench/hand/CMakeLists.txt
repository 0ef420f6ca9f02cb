# The ability-hand backend over a pty with digitus-hand-emulator: time per tick and serial
# round trip, 100 Hz (variant 2, 460800 baud) and 1 kHz (variant 3, 1 Mbaud). Prints figures.
add_executable(digitus-bench-hand bench_hand.cpp)
target_link_libraries(digitus-bench-hand PRIVATE digitus::gateway digitus::hand_emulator
                      digitus::warnings)
