# digitus-emg-source: EMG frames from a UCI/CSV recording or the synthetic generator.
digitus_add_library(emg_source_node
  SOURCES src/emg_source.cpp
  PUBLIC digitus::node_runtime digitus::intent)
add_executable(digitus-emg-source src/main.cpp)
target_link_libraries(digitus-emg-source PRIVATE digitus::emg_source_node digitus::warnings)
install(TARGETS digitus-emg-source EXPORT digitusTargets)
