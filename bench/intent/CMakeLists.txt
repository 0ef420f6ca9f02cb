# digitus-bench-intent: per-window cost (features + classification) of every classifier.
add_executable(digitus-bench-intent bench_intent.cpp)
target_link_libraries(digitus-bench-intent PRIVATE digitus::intent digitus::bench_harness
                      CLI11::CLI11 digitus::warnings)
