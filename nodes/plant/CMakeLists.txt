# digitus-plant: the simulated hand (plant_sim) as a bus participant, wall or lockstep clock.
digitus_add_library(plant_node
  SOURCES src/plant_node.cpp
  PUBLIC digitus::bus digitus::node_runtime digitus::plant_sim digitus::common)

add_executable(digitus-plant src/main.cpp)
target_link_libraries(digitus-plant PRIVATE digitus::plant_node digitus::warnings)
install(TARGETS digitus-plant EXPORT digitusTargets)
