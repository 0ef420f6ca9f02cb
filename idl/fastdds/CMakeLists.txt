# fastddsgen -> build/idl/fastdds. No -typeobject: Cyclone rejects TYPE_INFORMATION (DDS-NOTES.md).
find_package(fastcdr REQUIRED GLOBAL)
find_package(fastrtps REQUIRED GLOBAL)
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/digitus_fastdds)
set(_gen ${_out}/digitus.cxx ${_out}/digitus.h ${_out}/digitusPubSubTypes.cxx
         ${_out}/digitusPubSubTypes.h)
add_custom_command(
  OUTPUT ${_gen}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_out}
  COMMAND ${FASTDDSGEN} -replace -d ${_out} ${DIGITUS_IDL_FILE}
  DEPENDS ${DIGITUS_IDL_FILE}
  COMMENT "fastddsgen digitus.idl"
  VERBATIM)
add_library(digitus_idl_fastdds STATIC ${_out}/digitus.cxx ${_out}/digitusPubSubTypes.cxx)
add_library(digitus::idl_fastdds ALIAS digitus_idl_fastdds)
set_target_properties(digitus_idl_fastdds PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(digitus_idl_fastdds SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>)
target_link_libraries(digitus_idl_fastdds PUBLIC fastrtps fastcdr)
install(TARGETS digitus_idl_fastdds EXPORT digitusTargets)
