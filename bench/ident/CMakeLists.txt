# digitus-bench-ident: median times of ARX (100k samples), OE, PEM, N4SID (10k samples).
add_executable(digitus-bench-ident bench_ident.cpp)
target_link_libraries(digitus-bench-ident PRIVATE digitus::ident digitus::bench_harness CLI11::CLI11
                      digitus::warnings)
install(TARGETS digitus-bench-ident EXPORT digitusTargets)
