# digitus_add_catch_test(<name> SOURCES <files...> LIBS <targets...> LABELS <labels...>)
# One Catch2 executable; every TEST_CASE becomes a CTest test carrying LABELS
# (unit | integration | slow | interop ...). The shared real recordings are passed as the
# compile definition DIGITUS_SHARED_DATA.
find_package(Catch2 REQUIRED)
include(Catch)

function(digitus_add_catch_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain digitus::warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    DIGITUS_SHARED_DATA="${DIGITUS_SHARED_DATA}"
    DIGITUS_BINARY_DIR="${CMAKE_BINARY_DIR}"
    DIGITUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES LABELS "${T_LABELS}")
endfunction()
