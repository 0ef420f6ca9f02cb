# digitus-commission: the identification experiment on the live stack (docs/commissioning.md).
# digitus_commission is the tool's library (the pure experiment and report parts, the bus run,
# the hand side on digitus-launch's Supervisor), unit tested in tests/commission.
digitus_add_library(commission NO_INSTALL
  SOURCES
    src/experiment.cpp
    src/bus_run.cpp
    src/hand_side.cpp
    src/install.cpp
  PUBLIC digitus::bus digitus::common digitus::ident digitus::launch nlohmann_json::nlohmann_json
  PRIVATE digitus::plant_sim digitus::finger)

add_executable(digitus-commission main.cpp)
target_link_libraries(digitus-commission PRIVATE digitus::commission digitus_ident_plots
                      digitus::plant_sim digitus::controller CLI11::CLI11 digitus::warnings)
target_compile_definitions(digitus-commission PRIVATE
  DIGITUS_COMMISSION_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIGITUS_COMMISSION_BUILD_DIR="${PROJECT_BINARY_DIR}")
install(TARGETS digitus-commission)
