# digitus-bench-intent: per-window cost (features + classification) of every classifier, and
# (--bus VENDOR) the EMG -> GraspIntent latency over the bus through digitus::node::IntentNode.
add_executable(digitus-bench-intent bench_intent.cpp bus_latency.cpp)
target_link_libraries(digitus-bench-intent PRIVATE digitus::intent digitus::bench_harness
                      digitus::intent_node digitus::emg_source_node
                      CLI11::CLI11 digitus::warnings)
