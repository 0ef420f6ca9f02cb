# System identification (issue 3): excitation signals, logged-data handling, ARX/IV with order
# search, OE, PEM (ARMAX), N4SID, fit % and residual tests, and the method comparison that
# produces the CARIMA model file. Pure C++17 + Eigen: no DDS, no clocks, no threads.
add_library(digitus_ident
  src/excitation.cpp
  src/dataset.cpp
  src/arx.cpp
  src/oe_pem.cpp
  src/n4sid.cpp
  src/evaluate.cpp
  src/identify.cpp
)
add_library(digitus::ident ALIAS digitus_ident)
target_include_directories(digitus_ident PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_ident
  PUBLIC digitus::controller digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE digitus::warnings)
install(TARGETS digitus_ident EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
