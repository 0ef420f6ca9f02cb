include(${PROJECT_SOURCE_DIR}/cmake/DigitusTesting.cmake)

add_subdirectory(controller)
add_subdirectory(plant_sim)
add_subdirectory(trajectory)
add_subdirectory(sim)
add_subdirectory(ident)
add_subdirectory(bus)
add_subdirectory(intent)
