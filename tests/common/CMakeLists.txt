digitus_add_catch_test(test_common
  SOURCES test_csv.cpp
  LIBS digitus::common
  LABELS unit)
