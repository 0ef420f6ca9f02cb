digitus_add_catch_test(test_controller
  SOURCES test_poly.cpp test_carima.cpp
  LIBS digitus::controller
  LABELS unit)
