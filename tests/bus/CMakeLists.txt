# Bus tests. Unit tests use the in-process fake; DDS tests launch real processes (the probe),
# each on its own domain id (table below, 1..99 reserved for the bus), loopback-only, and in a
# private network namespace when run as root (run_isolated.sh).
add_executable(digitus-bus-probe probe/digitus_bus_probe.cpp)
target_link_libraries(digitus-bus-probe PRIVATE digitus::bus digitus::warnings)

digitus_add_catch_test(test_bus
  SOURCES test_bus_fake.cpp test_bus_json.cpp test_bus_config.cpp test_bus_alloc.cpp
  LIBS digitus_test_alloc digitus::bus
  LABELS unit)
target_include_directories(test_bus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/probe)
# Takes one CPU at SCHED_FIFO for 20 ms: alone.
digitus_add_catch_test(test_bus_rt SERIAL
  SOURCES test_bus_producer_lock.cpp
  LIBS digitus::bus
  LABELS unit)

if(NOT (DIGITUS_WITH_FASTDDS AND DIGITUS_WITH_CYCLONEDDS))
  message(STATUS "bus: multi-process DDS tests need both vendors; only unit tests added")
  return()
endif()
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_isolated.sh)
set(_env "PROBE=$<TARGET_FILE:digitus-bus-probe>;TOPIC_TOOL=$<TARGET_FILE:digitus-topic>;DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(TARGET digitus-bench-bus)
  list(APPEND _env "BENCH=$<TARGET_FILE:digitus-bench-bus>")
endif()

# digitus_bus_shell_test(<name> <domain id> <labels> <scenario args...>)
function(digitus_bus_shell_test name domain labels)
  add_test(NAME ${name} COMMAND bash ${_run} ${domain} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 60
                       ENVIRONMENT "${_env}")
endfunction()

# Every type, keyed instances included, in separate processes, all four vendor pairs.
digitus_bus_shell_test(bus_interop_fastdds_to_cyclonedds 11 "integration;interop" interop fastdds cyclonedds)
digitus_bus_shell_test(bus_interop_cyclonedds_to_fastdds 12 "integration;interop" interop cyclonedds fastdds)
digitus_bus_shell_test(bus_interop_fastdds_to_fastdds 13 "integration" interop fastdds fastdds)
digitus_bus_shell_test(bus_interop_cyclonedds_to_cyclonedds 14 "integration" interop cyclonedds cyclonedds)
# kill -9 of a writer: deadline missed and liveliness lost within deadline/lease + slack.
digitus_bus_shell_test(bus_fault_fastdds 21 "integration" fault fastdds fastdds)
digitus_bus_shell_test(bus_fault_cyclonedds 22 "integration" fault cyclonedds cyclonedds)
digitus_bus_shell_test(bus_fault_fastdds_to_cyclonedds 23 "integration;interop" fault fastdds cyclonedds)
digitus_bus_shell_test(bus_fault_cyclonedds_to_fastdds 24 "integration;interop" fault cyclonedds fastdds)
# A reader destroyed during its own data callback: the destructor waits for it, nothing runs
# after it (both vendors).
digitus_bus_shell_test(bus_reader_teardown 25 "integration" teardown fastdds cyclonedds)
# Write batching (Writer::Send::kBatch + flush): held until the flush on Cyclone, into either
# vendor's reader; sent at once by Fast DDS 2.9.
digitus_bus_shell_test(bus_batch_cyclonedds 26 "integration" batch cyclonedds cyclonedds)
digitus_bus_shell_test(bus_batch_cyclonedds_to_fastdds 27 "integration;interop" batch cyclonedds fastdds)
digitus_bus_shell_test(bus_batch_fastdds 28 "integration" batch fastdds fastdds)
# Exclusive ownership: the next-strongest live writer takes the keyed instance over.
digitus_bus_shell_test(bus_owner_fastdds 31 "integration" owner fastdds fastdds)
digitus_bus_shell_test(bus_owner_cyclonedds 32 "integration" owner cyclonedds cyclonedds)
digitus_bus_shell_test(bus_owner_fastdds_to_cyclonedds 33 "integration;interop" owner fastdds cyclonedds)
digitus_bus_shell_test(bus_owner_cyclonedds_to_fastdds 34 "integration;interop" owner cyclonedds fastdds)
# Bad configuration fails loudly.
digitus_bus_shell_test(bus_incompat_fastdds 41 "integration" incompat fastdds fastdds)
digitus_bus_shell_test(bus_incompat_cyclonedds 42 "integration" incompat cyclonedds cyclonedds)
digitus_bus_shell_test(bus_incompat_fastdds_to_cyclonedds 43 "integration;interop" incompat fastdds cyclonedds)
digitus_bus_shell_test(bus_incompat_cyclonedds_to_fastdds 45 "integration;interop" incompat cyclonedds fastdds)
digitus_bus_shell_test(bus_bad_config 44 "integration" badconfig fastdds cyclonedds)
# Vendor profiles of deploy/dds (loopback variants) really connect.
digitus_bus_shell_test(bus_profiles 51 "integration;interop" profiles fastdds cyclonedds)
# The multi-board profiles across a veth pair into a child network namespace (root only:
# skipped otherwise).
digitus_bus_shell_test(bus_multiboard_fastdds_to_cyclonedds 52 "integration;interop" multiboard fastdds cyclonedds)
digitus_bus_shell_test(bus_multiboard_cyclonedds_to_fastdds 53 "integration;interop" multiboard cyclonedds fastdds)
set_tests_properties(bus_multiboard_fastdds_to_cyclonedds bus_multiboard_cyclonedds_to_fastdds
                     PROPERTIES SKIP_RETURN_CODE 77)
# Tools.
digitus_bus_shell_test(bus_topic_tool 61 "integration" topic cyclonedds fastdds)
if(TARGET digitus-bench-bus)
  digitus_bus_shell_test(bus_bench_smoke 71 "integration" bench fastdds cyclonedds)  # 71..74
endif()
