# Small utilities shared by every layer: the error types and the text of an error message.
add_library(digitus_common INTERFACE)
add_library(digitus::common ALIAS digitus_common)
target_include_directories(digitus_common INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(digitus_common INTERFACE cxx_std_17)
install(TARGETS digitus_common EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
