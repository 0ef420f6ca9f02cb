# idlc -> build/idl/cyclonedds (C99; the project enables C). @final, XCDR1 (DDS-NOTES.md).
find_package(CycloneDDS REQUIRED GLOBAL)
idlc_generate(TARGET digitus_idl_cyclonedds_gen FILES ${DIGITUS_IDL_FILE}
              DEFAULT_EXTENSIBILITY final)
get_target_property(_src digitus_idl_cyclonedds_gen INTERFACE_SOURCES)
add_library(digitus_idl_cyclonedds STATIC ${_src})
add_library(digitus::idl_cyclonedds ALIAS digitus_idl_cyclonedds)
set_target_properties(digitus_idl_cyclonedds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(digitus_idl_cyclonedds SYSTEM PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/..>)
target_link_libraries(digitus_idl_cyclonedds PUBLIC CycloneDDS::ddsc)
install(TARGETS digitus_idl_cyclonedds EXPORT digitusTargets)
