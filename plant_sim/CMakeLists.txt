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
