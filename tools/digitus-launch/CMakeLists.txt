# digitus-launch: manifests -> supervised processes + a bus monitor -> run report (docs/launch.md).
# digitus_launch is the tool's library (manifest, supervisor, monitor, plant log), unit tested
# in tests/launch.
add_library(digitus_launch
  src/manifest.cpp
  src/supervisor.cpp
  src/monitor.cpp
  src/plant_log.cpp)
add_library(digitus::launch ALIAS digitus_launch)
target_include_directories(digitus_launch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_launch
  PUBLIC digitus::bus digitus::common nlohmann_json::nlohmann_json
  PRIVATE digitus::node_runtime digitus::controller digitus::plot yaml-cpp digitus::warnings)

add_executable(digitus-launch main.cpp)
target_link_libraries(digitus-launch PRIVATE digitus::launch CLI11::CLI11 digitus::warnings)
target_compile_definitions(digitus-launch PRIVATE
  DIGITUS_LAUNCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DIGITUS_LAUNCH_BUILD_DIR="${PROJECT_BINARY_DIR}")

add_executable(digitus-plot-run plot_main.cpp)
target_link_libraries(digitus-plot-run PRIVATE digitus::launch CLI11::CLI11 digitus::warnings)

install(TARGETS digitus-launch digitus-plot-run)
