# The simulated plant: finger and six-DoF hand physics, encoder, supply (docs/plant_sim.md).
# Core layer: C++17 + yaml-cpp for the parameter file; no DDS, no clocks, no threads.
add_library(digitus_plant_sim
  src/params.cpp
  src/finger.cpp
  src/hand.cpp
)
add_library(digitus::plant_sim ALIAS digitus_plant_sim)
target_include_directories(digitus_plant_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_plant_sim
  PUBLIC digitus::common
  PRIVATE yaml-cpp digitus::warnings)
install(TARGETS digitus_plant_sim EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES config/hand_default.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus)

if(DIGITUS_BUILD_BENCH)
  # Times Finger::step / Hand::step (prints figures, never asserts). The harness target is
  # defined later in bench/; target names resolve at generate time.
  add_executable(digitus_bench_plant_step bench/bench_plant_step.cpp)
  target_link_libraries(digitus_bench_plant_step PRIVATE digitus_plant_sim
    digitus_bench_harness digitus::warnings)
endif()

# Example: the paper's open-loop PRBS experiment on the simulated finger (CSV + gnuplot PNG).
add_executable(digitus_plant_prbs examples/plant_prbs.cpp)
target_link_libraries(digitus_plant_prbs PRIVATE digitus_plant_sim CLI11::CLI11 digitus::warnings)
