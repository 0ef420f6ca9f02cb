# The simulated plant: finger and six-DoF hand physics, encoder, supply (docs/plant_sim.md).
# Core layer: C++17 + yaml-cpp for the parameter file; no DDS, no clocks, no threads.
digitus_add_library(plant_sim
  SOURCES
    src/params.cpp
    src/finger.cpp
    src/hand.cpp
  PUBLIC digitus::common
  PRIVATE yaml-cpp)
install(FILES config/hand_default.yaml config/hand_ability.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus)
