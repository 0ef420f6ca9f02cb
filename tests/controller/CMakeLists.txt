digitus_add_catch_test(test_controller
  SOURCES test_poly.cpp test_carima.cpp test_gpc.cpp test_qp.cpp test_pid.cpp test_metrics.cpp
          test_duty_rules.cpp
  LIBS digitus::controller
  LABELS unit)

# Its own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_controller_no_alloc
  SOURCES test_no_alloc.cpp
  LIBS digitus_test_alloc digitus::controller
  LABELS unit)
