digitus_add_catch_test(test_ident
  SOURCES test_data.cpp test_methods.cpp test_n4sid.cpp test_identify.cpp
  LIBS digitus::ident
  LABELS unit)

# Smoke runs of the programs (they exist only when their folders are built).
digitus_add_catch_test(test_ident_tools
  SOURCES test_tools.cpp
  LIBS digitus::controller nlohmann_json::nlohmann_json
  LABELS unit)
if(TARGET digitus-ident)
  target_compile_definitions(test_ident_tools PRIVATE
    DIGITUS_IDENT_TOOL="$<TARGET_FILE:digitus-ident>")
  add_dependencies(test_ident_tools digitus-ident)
endif()
if(TARGET digitus-bench-ident)
  target_compile_definitions(test_ident_tools PRIVATE
    DIGITUS_BENCH_IDENT="$<TARGET_FILE:digitus-bench-ident>")
  add_dependencies(test_ident_tools digitus-bench-ident)
endif()
