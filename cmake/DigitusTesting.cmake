# digitus_add_catch_test(<name> [SERIAL] SOURCES <files...> LIBS <targets...> LABELS <labels...>)
# One Catch2 executable; every TEST_CASE becomes a CTest test carrying LABELS
# (unit | integration | slow | interop ...); SERIAL runs them alone (RUN_SERIAL: tests that
# take a CPU at SCHED_FIFO, which would delay the wall-clock tests beside them). The shared real recordings are passed as the
# compile definition DIGITUS_SHARED_DATA.
find_package(Catch2 REQUIRED)
include(Catch)

function(digitus_add_catch_test name)
  cmake_parse_arguments(T "SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE Catch2::Catch2WithMain digitus::warnings ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    DIGITUS_SHARED_DATA="${DIGITUS_SHARED_DATA}"
    DIGITUS_BINARY_DIR="${CMAKE_BINARY_DIR}"
    DIGITUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  set(_props LABELS "${T_LABELS}")
  if(T_SERIAL)
    list(APPEND _props RUN_SERIAL TRUE)
  endif()
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES ${_props})
  foreach(label IN LISTS T_LABELS)
    digitus_label_needs(${label} ${name})
  endforeach()
endfunction()

# Label targets: digitus_tests_<label> builds every executable the tests of that label run
# (e.g. `cmake --build --preset asan --target digitus_tests_unit`), so the sanitizer builds
# compile only what `ctest -L unit` needs, not the integration programs. digitus_add_catch_test
# registers its executable under each of its labels; anything else (a plain add_test running
# a program) is registered with digitus_label_needs(<label> <targets...>). The targets are
# made at the end of the top-level configure, once every folder has registered.
function(digitus_label_needs label)
  set_property(GLOBAL APPEND PROPERTY DIGITUS_LABEL_NEEDS_${label} ${ARGN})
  set_property(GLOBAL APPEND PROPERTY DIGITUS_LABELS ${label})
endfunction()

function(_digitus_make_label_targets)
  get_property(labels GLOBAL PROPERTY DIGITUS_LABELS)
  list(REMOVE_DUPLICATES labels)
  foreach(label IN LISTS labels)
    get_property(needs GLOBAL PROPERTY DIGITUS_LABEL_NEEDS_${label})
    list(REMOVE_DUPLICATES needs)
    add_custom_target(digitus_tests_${label})
    foreach(t IN LISTS needs)
      if(TARGET ${t})
        add_dependencies(digitus_tests_${label} ${t})
      endif()
    endforeach()
  endforeach()
endfunction()

get_property(_digitus_label_deferred GLOBAL PROPERTY DIGITUS_LABEL_DEFERRED)
if(NOT _digitus_label_deferred)
  set_property(GLOBAL PROPERTY DIGITUS_LABEL_DEFERRED TRUE)
  cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _digitus_make_label_targets)
  # test_intent_cli:* (label unit, tests/intent) run the digitus-train program.
  digitus_label_needs(unit digitus-train)
endif()
