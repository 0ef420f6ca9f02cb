# Finger::step and Hand::step times (one 10 ms controller period each).
add_executable(digitus-bench-plant bench_plant.cpp)
target_link_libraries(digitus-bench-plant PRIVATE digitus::plant_sim digitus::bench_harness
                      digitus::warnings)
