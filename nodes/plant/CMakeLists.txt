# digitus-plant: the simulated hand (plant_sim) as a bus participant, wall or lockstep clock.
add_library(digitus_plant_node src/plant_node.cpp)
add_library(digitus::plant_node ALIAS digitus_plant_node)
target_include_directories(digitus_plant_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_plant_node
  PUBLIC digitus::bus digitus::node_runtime digitus::plant_sim digitus::common
  PRIVATE digitus::warnings)
install(TARGETS digitus_plant_node EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

add_executable(digitus-plant src/main.cpp)
target_link_libraries(digitus-plant PRIVATE digitus::plant_node digitus::warnings)
install(TARGETS digitus-plant EXPORT digitusTargets)
