# Offline closed-loop simulation: a finger controller (controller/) against the simulated
# finger (plant_sim/), with the paper's scenarios. Shared by digitus-sim, the benchmarks and
# the lockstep-equivalence checks of the distributed stack.
add_library(digitus_sim
  src/scenario.cpp
  src/closed_loop.cpp
  src/identify.cpp
)
add_library(digitus::sim ALIAS digitus_sim)
target_include_directories(digitus_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_sim
  PUBLIC digitus::controller digitus::plant_sim digitus::ident digitus::trajectory
  PRIVATE digitus::warnings)
install(TARGETS digitus_sim EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
