# Offline closed-loop simulation: a finger controller (controller/) against the simulated
# finger (plant_sim/), with the paper's scenarios. Shared by digitus-sim, the benchmarks and
# the lockstep-equivalence checks of the distributed stack.
digitus_add_library(sim
  SOURCES
    src/scenario.cpp
    src/closed_loop.cpp
    src/identify.cpp
  PUBLIC digitus::controller digitus::plant_sim digitus::ident digitus::trajectory)
