# Topic types: one IDL (digitus.idl), code generated at build time for each vendor into its own
# build folder (never committed). Both vendors by default; DIGITUS_WITH_FASTDDS /
# DIGITUS_WITH_CYCLONEDDS (top level) build only one.
set(DIGITUS_IDL_FILE ${CMAKE_CURRENT_SOURCE_DIR}/digitus.idl)
if(DIGITUS_WITH_FASTDDS)
  add_subdirectory(fastdds)
endif()
if(DIGITUS_WITH_CYCLONEDDS)
  add_subdirectory(cyclonedds)
endif()
