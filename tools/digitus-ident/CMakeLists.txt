# digitus-ident: identify a finger (or any SISO plant) from logged t,u,y CSVs and write the
# report JSON and the CARIMA model file the GPC loads.
# The report figures are shared with digitus-sim --scenario identify.
add_library(digitus_ident_plots STATIC plot.cpp)
target_include_directories(digitus_ident_plots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(digitus_ident_plots PUBLIC digitus::ident PRIVATE digitus::plot digitus::warnings)

add_executable(digitus-ident main.cpp)
target_link_libraries(digitus-ident PRIVATE digitus_ident_plots digitus::ident CLI11::CLI11
                      digitus::warnings)
install(TARGETS digitus-ident)
