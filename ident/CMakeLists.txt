# System identification (issue 3): excitation signals, logged-data handling, ARX/IV with order
# search, OE, PEM (ARMAX), N4SID, fit % and residual tests, and the method comparison that
# produces the CARIMA model file. Pure C++17 + Eigen: no DDS, no clocks, no threads.
digitus_add_library(ident
  SOURCES
    src/excitation.cpp
    src/dataset.cpp
    src/arx.cpp
    src/oe_pem.cpp
    src/n4sid.cpp
    src/evaluate.cpp
    src/identify.cpp
  PUBLIC digitus::controller digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json)
