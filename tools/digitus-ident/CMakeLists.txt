# digitus-ident: identify a finger (or any SISO plant) from logged t,u,y CSVs and write the
# report JSON and the CARIMA model file the GPC loads.
add_executable(digitus-ident main.cpp plot.cpp)
target_link_libraries(digitus-ident PRIVATE digitus::ident CLI11::CLI11 digitus::warnings)
install(TARGETS digitus-ident EXPORT digitusTargets)
