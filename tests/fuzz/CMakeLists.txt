# Fuzz targets (docs/testing.md). Each target is one LLVMFuzzerTestOneInput over one parser
# or the gateway's command path, built twice:
#  - fuzz_replay_<name>: in every build (gcc too), a main that feeds each file of
#    corpus/<name>/ to the target; the CTest test fuzz_replay:<name> (label fuzz) runs it, so
#    the default suite replays every corpus;
#  - fuzz_<name>: the libFuzzer binary, only with DIGITUS_FUZZ=ON and clang (preset `fuzz`,
#    build-fuzz/, which also instruments the libraries: see CMakePresets.json).
option(DIGITUS_FUZZ "Build the libFuzzer targets (clang only)" OFF)
if(DIGITUS_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DIGITUS_FUZZ needs clang (libFuzzer); use the preset `fuzz`")
endif()

set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# digitus_fuzz_target(<name> SOURCES <files...> LIBS <targets...>)
function(digitus_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_replay_${name} ${F_SOURCES} replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE digitus::warnings ${F_LIBS})
  add_test(NAME fuzz_replay:${name} COMMAND fuzz_replay_${name} ${_corpus}/${name})
  digitus_label_needs(fuzz fuzz_replay_${name})
  set_tests_properties(fuzz_replay:${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  if(DIGITUS_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE digitus::warnings ${F_LIBS})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(digitus_fuzzers fuzz_${name})
  endif()
endfunction()

if(DIGITUS_FUZZ)
  add_custom_target(digitus_fuzzers)
endif()

digitus_fuzz_target(model SOURCES fuzz_model.cpp LIBS digitus::controller)
digitus_fuzz_target(bus_json SOURCES fuzz_bus_json.cpp LIBS digitus::bus)
digitus_fuzz_target(gateway_command SOURCES fuzz_gateway_command.cpp LIBS digitus::gateway)
digitus_fuzz_target(manifest SOURCES fuzz_manifest.cpp LIBS digitus::launch)
digitus_fuzz_target(config_yaml SOURCES fuzz_config_yaml.cpp
  LIBS digitus::gateway digitus::plant_node digitus::finger digitus::plant_sim
       digitus::trajectory yaml-cpp)
# The CSV reader is header-only (digitus/common/csv.hpp).
digitus_fuzz_target(csv SOURCES fuzz_csv.cpp LIBS digitus::common)
