# The numerical control core: CARIMA models, GPC (unconstrained and constrained), PID, tuning,
# closed-loop metrics. Eigen and small utilities only: no DDS, no clocks, no threads.
add_library(digitus_controller
  src/poly.cpp
  src/carima.cpp
  src/qp.cpp
  src/gpc.cpp
  src/pid.cpp
  src/metrics.cpp
  src/finger_controller.cpp
)
add_library(digitus::controller ALIAS digitus_controller)
target_include_directories(digitus_controller PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_controller
  PUBLIC digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE digitus::warnings)
install(TARGETS digitus_controller EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
