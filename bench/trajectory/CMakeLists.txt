# window(), a generator tick, request() and align_window() times.
add_executable(digitus-bench-trajectory bench_trajectory.cpp)
target_link_libraries(digitus-bench-trajectory PRIVATE digitus::trajectory
                      digitus::bench_harness digitus::warnings)
