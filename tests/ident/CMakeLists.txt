digitus_add_catch_test(test_ident
  SOURCES test_data.cpp test_methods.cpp test_identify.cpp
  LIBS digitus::ident
  LABELS unit)
