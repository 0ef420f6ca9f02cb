# Tests of digitus-emg-source and digitus-intent. Unit tests drive the node classes over the
# fake bus; multi-process tests (failover, runtime swap) launch the real executables, each on
# its own domain id (190..220), loopback-only, in a private network namespace when root.
digitus_add_catch_test(test_nodes_intent
  SOURCES test_intent_nodes.cpp
  LIBS digitus::emg_source_node digitus::intent_node digitus_test_support
  LABELS unit)

add_executable(digitus-intent-probe intent_probe.cpp)
target_link_libraries(digitus-intent-probe PRIVATE digitus::node_runtime digitus::warnings)

if(NOT (DIGITUS_WITH_FASTDDS AND DIGITUS_WITH_CYCLONEDDS))
  message(STATUS "nodes_intent: multi-process tests need both vendors; only unit tests added")
  return()
endif()
set(_run ${CMAKE_CURRENT_SOURCE_DIR}/run_intent_stack.sh)
set(_env "EMG_SOURCE=$<TARGET_FILE:digitus-emg-source>;INTENT=$<TARGET_FILE:digitus-intent>;PROBE=$<TARGET_FILE:digitus-intent-probe>;TRAIN=$<TARGET_FILE:digitus-train>")

# digitus_intent_stack_test(<name> <domain id> <labels> <scenario> <vendor source> <vendor intent>)
function(digitus_intent_stack_test name domain labels)
  add_test(NAME ${name} COMMAND bash ${_run} ${domain} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT 90 ENVIRONMENT "${_env}")
endfunction()
# kill -9 the primary classifier: the standby drives intent/grasp within the lease.
digitus_intent_stack_test(nodes_intent_failover_cyclonedds 200 "integration" failover cyclonedds cyclonedds)
digitus_intent_stack_test(nodes_intent_failover_fastdds 201 "integration" failover fastdds fastdds)
digitus_intent_stack_test(nodes_intent_failover_mixed 202 "integration;interop" failover cyclonedds fastdds)
# A stronger classifier started at run time replaces the running one; nothing restarts.
digitus_intent_stack_test(nodes_intent_swap_cyclonedds 205 "integration" swap cyclonedds cyclonedds)
digitus_intent_stack_test(nodes_intent_swap_fastdds 206 "integration" swap fastdds fastdds)
