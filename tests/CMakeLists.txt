include(${PROJECT_SOURCE_DIR}/cmake/DigitusTesting.cmake)

add_subdirectory(support)

add_subdirectory(controller)
add_subdirectory(plant_sim)
add_subdirectory(trajectory)
add_subdirectory(sim)
add_subdirectory(ident)
add_subdirectory(bus)
add_subdirectory(intent)
add_subdirectory(nodes_control)
add_subdirectory(nodes_intent)
add_subdirectory(stack)
