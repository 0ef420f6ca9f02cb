add_executable(digitus-bench-control bench_control.cpp)
target_link_libraries(digitus-bench-control PRIVATE digitus::sim digitus::bench_harness
                      CLI11::CLI11 digitus::warnings)
