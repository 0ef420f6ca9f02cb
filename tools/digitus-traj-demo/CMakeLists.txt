# A grasp script through the trajectory generator offline: CSV of the six set points, PNG.
add_executable(digitus-traj-demo main.cpp)
target_link_libraries(digitus-traj-demo PRIVATE digitus::trajectory digitus::plot CLI11::CLI11
                      digitus::warnings)
