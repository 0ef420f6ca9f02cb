digitus_add_catch_test(test_trajectory
  SOURCES test_profile.cpp test_grasp_library.cpp test_planner.cpp test_script.cpp
          test_window_align.cpp test_generator.cpp test_setpoints.cpp
  LIBS digitus::trajectory
  LABELS unit)

# Own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_trajectory_no_alloc
  SOURCES test_no_alloc.cpp
  LIBS digitus_test_alloc digitus::trajectory
  LABELS unit)

# Windows from the planner into the GPC of digitus::controller (the paper's preview).
digitus_add_catch_test(test_trajectory_preview_gpc
  SOURCES test_preview_gpc.cpp
  LIBS digitus::trajectory digitus::controller
  LABELS unit)
