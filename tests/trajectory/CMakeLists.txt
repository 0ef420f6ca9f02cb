digitus_add_catch_test(test_trajectory
  SOURCES test_profile.cpp test_grasp_library.cpp test_planner.cpp test_script.cpp
          test_window_align.cpp test_generator.cpp
  LIBS digitus::trajectory
  LABELS unit)

# Own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_trajectory_no_alloc
  SOURCES test_no_alloc.cpp
  LIBS digitus::trajectory
  LABELS unit)
