# digitus-emg-source: EMG frames from a UCI/CSV recording or the synthetic generator.
add_library(digitus_emg_source_node src/emg_source.cpp)
add_library(digitus::emg_source_node ALIAS digitus_emg_source_node)
target_include_directories(digitus_emg_source_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_emg_source_node
  PUBLIC digitus::node_runtime digitus::intent
  PRIVATE digitus::warnings)
add_executable(digitus-emg-source src/main.cpp)
target_link_libraries(digitus-emg-source PRIVATE digitus::emg_source_node digitus::warnings)
install(TARGETS digitus_emg_source_node digitus-emg-source EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
