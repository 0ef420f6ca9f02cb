# digitus-launch: manifests -> supervised processes + a bus monitor -> run report (docs/launch.md).
# digitus_launch is the tool's library (manifest, supervisor, monitor, plant log, incidents),
# unit tested in tests/launch. NO_INSTALL: only the two programs are installed (the library
# links the uninstalled digitus::plot and is not part of the exported package).
digitus_add_library(launch NO_INSTALL
  SOURCES
    src/manifest.cpp
    src/supervisor.cpp
    src/monitor.cpp
    src/plant_log.cpp
    src/incidents.cpp
    src/stall_watch.cpp
    src/board_emit.cpp
  PUBLIC digitus::bus digitus::common digitus::node_runtime nlohmann_json::nlohmann_json
  PRIVATE digitus::controller digitus::plot yaml-cpp)

add_executable(digitus-launch main.cpp board_cli.cpp)
target_link_libraries(digitus-launch PRIVATE digitus::launch CLI11::CLI11 digitus::warnings)
target_compile_definitions(digitus-launch PRIVATE
  DIGITUS_LAUNCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIGITUS_LAUNCH_BUILD_DIR="${PROJECT_BINARY_DIR}")

add_executable(digitus-plot-run plot_main.cpp)
target_link_libraries(digitus-plot-run PRIVATE digitus::launch CLI11::CLI11 digitus::warnings)

install(TARGETS digitus-launch digitus-plot-run)
