# digitus-bench-bus: round-trip latency per vendor path vs raw UDP (prints, never asserts).
add_executable(digitus-bench-bus bench_bus.cpp)
target_link_libraries(digitus-bench-bus PRIVATE digitus::bus digitus::bench_harness digitus::warnings)
install(TARGETS digitus-bench-bus)
