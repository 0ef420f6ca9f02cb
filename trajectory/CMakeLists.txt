# The trajectory generator (docs/trajectory.md): grasp library (YAML), transition profiles,
# the planner that fills preview windows, scripted grasp sequences, window alignment.
# Core layer: C++17 + yaml-cpp; no DDS, no clocks, no threads.

# The shipped grasp library is also the embedded default: its text is copied into a source
# file in the build tree at configure time (re-run when the YAML changes).
set(DIGITUS_GRASPS_FILE ${CMAKE_CURRENT_SOURCE_DIR}/config/grasps.yaml)
file(READ ${DIGITUS_GRASPS_FILE} DIGITUS_GRASPS_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${DIGITUS_GRASPS_FILE})
configure_file(src/default_grasps.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_grasps.cpp @ONLY)

digitus_add_library(trajectory
  SOURCES
    src/profile.cpp
    src/grasp_library.cpp
    src/planner.cpp
    src/script.cpp
    src/setpoints.cpp
    src/window_align.cpp
    src/generator.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/default_grasps.cpp
  PUBLIC digitus::common
  PRIVATE yaml-cpp)
install(FILES config/grasps.yaml config/trajectory.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus)
