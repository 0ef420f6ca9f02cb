# The numerical control core: CARIMA models, GPC (unconstrained and constrained), PID, tuning,
# closed-loop metrics. Eigen and small utilities only: no DDS, no clocks, no threads.
digitus_add_library(controller
  SOURCES
    src/poly.cpp
    src/carima.cpp
    src/qp.cpp
    src/gpc.cpp
    src/pid.cpp
    src/metrics.cpp
    src/finger_controller.cpp
  PUBLIC digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json)
