add_executable(digitus-sim main.cpp)
target_link_libraries(digitus-sim PRIVATE digitus::sim digitus::plot digitus_ident_plots
                      CLI11::CLI11 digitus::warnings)
install(TARGETS digitus-sim)
