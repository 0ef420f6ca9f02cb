# Stack tests (gateway + plant). Unit tests drive the node classes over the fake bus;
# multi-process tests start the real executables, each on its own domain id (100..129 are
# this folder's), loopback-only, in a private network namespace when root (run_stack.sh).
digitus_add_catch_test(test_stack_gateway
  SOURCES test_gateway_core.cpp test_gateway_parts.cpp test_gateway_node.cpp
  LIBS digitus::gateway digitus_test_support
  LABELS unit)
# The gateway's property test: 1e6 seeded random streams against its invariants.
digitus_add_catch_test(test_stack_gateway_property
  SOURCES test_gateway_property.cpp
  LIBS digitus::gateway
  LABELS unit)
digitus_add_catch_test(test_stack_plant
  SOURCES test_plant_node.cpp
  LIBS digitus::plant_node
  LABELS unit)

# A stand-in controller (square wave or rogue bursts) for the multi-process tests.
add_executable(digitus-stack-commander commander.cpp)
target_link_libraries(digitus-stack-commander PRIVATE digitus::node_runtime digitus::warnings)
# The launcher's machine-stall watch for the wall-clock scenarios of run_stack.sh, which start
# their processes without the launcher: which gaps and SAFE ticks a machine stall explains.
add_executable(digitus-stack-stall-watch stall_watch.cpp)
target_link_libraries(digitus-stack-stall-watch PRIVATE digitus::launch digitus::warnings)
add_test(NAME stack_stall_explain
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stall_explain_test.sh
                 $<TARGET_FILE:digitus-stack-stall-watch>)
set_tests_properties(stack_stall_explain PROPERTIES LABELS "unit" TIMEOUT 30)
digitus_label_needs(unit digitus-stack-stall-watch)

if(NOT (DIGITUS_WITH_FASTDDS AND DIGITUS_WITH_CYCLONEDDS))
  message(STATUS "stack: multi-process tests need both vendors; only unit tests added")
  return()
endif()
set(_env "PLANT=$<TARGET_FILE:digitus-plant>;GATEWAY=$<TARGET_FILE:digitus-gateway>;COMMANDER=$<TARGET_FILE:digitus-stack-commander>;TOPIC_TOOL=$<TARGET_FILE:digitus-topic>;STALL_WATCH=$<TARGET_FILE:digitus-stack-stall-watch>")
# digitus_stack_test(<name> <domain id 100..129> <scenario> <vendor of plant+gateway> <vendor of commanders>)
function(digitus_stack_test name domain scenario va vb)
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_stack.sh ${domain} ${scenario} ${va} ${vb})
  set_tests_properties(${name} PROPERTIES LABELS "integration" TIMEOUT 60 ENVIRONMENT "${_env}")
endfunction()
# Rogue commands (NaN, out of range, stale, future, out of sequence, duplicate tick, wrong
# owner) are rejected and counted; none reaches the plant.
digitus_stack_test(stack_gw_rogue 100 rogue cyclonedds cyclonedds)
# kill -9 one controller: its finger SAFE (duty 0) within 2 Ts of the deadline, the other
# finger unaffected.
digitus_stack_test(stack_gw_deadline 101 deadline fastdds fastdds)
# Lockstep: the plant waits for every tick's actuation; mixed vendors.
digitus_stack_test(stack_gw_lockstep_mixed 102 lockstep fastdds cyclonedds)
digitus_stack_test(stack_gw_deadline_cyclonedds 103 deadline cyclonedds cyclonedds)
# SIGSTOP a controller -> SAFE, SIGCONT -> recovers; the e-stop topic zeroes every finger.
digitus_stack_test(stack_gw_stall 104 stall cyclonedds fastdds)
digitus_stack_test(stack_gw_estop 105 estop cyclonedds cyclonedds)
# The plant stopped (no tick deadline can fire), kill -9 one controller: liveliness by writer
# alone puts its finger SAFE, the other stays ACTIVE. Cyclone DDS only. Not with the gateway
# on Fast DDS 2.9 (Debian 12): its reader
# takes every AUTOMATIC writer as alive while any writer of that kind in another participant
# is (eProsima/Fast-DDS#4373, fixed upstream after 2.9), so a dead controller beside a live
# one is seen only at its participant lease (20 s); there the tick deadline (2 Ts,
# stack_gw_deadline) is what puts the finger SAFE. docs/gateway.md, "Liveliness".
digitus_stack_test(stack_gw_liveliness_cyclonedds 110 liveliness cyclonedds cyclonedds)
# Not with Fast DDS controllers either, yet: in a loaded run a Cyclone gateway also
# saw the live Fast DDS controller lose liveliness within 0.6 s of the other's kill
# (docs/gateway.md, "Liveliness"; open under issue 10).
# Its own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_stack_no_alloc
  SOURCES test_stack_no_alloc.cpp
  LIBS digitus_test_alloc digitus::gateway digitus::plant_node
  LABELS unit)

# Timed to the tick (wall clock, 2 Ts limits) on 2 shared cores: run them alone, as the
# launcher's wall-clock tests (one deadline test failed once beside the parallel suite).
set_tests_properties(stack_gw_deadline stack_gw_deadline_cyclonedds stack_gw_stall
                     stack_gw_liveliness_cyclonedds
                     PROPERTIES RUN_SERIAL TRUE)

# Lockstep equivalence: the seed ramp on one finger, distributed (plant, gateway, trajectory
# replaying the reference, finger controller; real processes) == digitus-sim offline, every
# tick's set point, position and duty to 1e-9. One vendor, and mixed (hand on Fast DDS,
# control on Cyclone DDS). `_freeze_`: the same through a 0.3 s SIGSTOP of the controller, the
# trajectory and the gateway in turn (past the command lease: lockstep keeps no wall time).
if(TARGET digitus-sim AND TARGET digitus-finger AND TARGET digitus-trajectory)
  set(_eq_env "${_env};SIM=$<TARGET_FILE:digitus-sim>;FINGER=$<TARGET_FILE:digitus-finger>;TRAJECTORY=$<TARGET_FILE:digitus-trajectory>")
  foreach(_eq "stack_equivalence_cyclonedds 106 cyclonedds cyclonedds gpc_preview"
              "stack_equivalence_mixed 107 fastdds cyclonedds gpc_preview"
              "stack_equivalence_pid_fastdds 108 fastdds fastdds pid"
              "stack_equivalence_freeze_fastdds 111 fastdds fastdds gpc_preview freeze"
              "stack_equivalence_freeze_cyclonedds 112 cyclonedds cyclonedds gpc_preview freeze")
    separate_arguments(_a UNIX_COMMAND "${_eq}")
    list(GET _a 0 _name)
    list(SUBLIST _a 1 -1 _args)
    add_test(NAME ${_name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_equivalence.sh ${_args})
    set_tests_properties(${_name} PROPERTIES LABELS "integration" TIMEOUT 120 ENVIRONMENT "${_eq_env}")
  endforeach()
endif()

# kill -9 a real finger controller, then restart it: SAFE, the other finger unaffected, a
# bumpless take-over by the new process. Wall clock: run alone.
if(TARGET digitus-sim AND TARGET digitus-finger AND TARGET digitus-trajectory)
  add_test(NAME stack_restart_bumpless
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_restart.sh 109 cyclonedds fastdds)
  # Labelled `unstable` until 2026-12-24; its history: docs/testing.md, docs/realtime.md.
  set_tests_properties(stack_restart_bumpless PROPERTIES
    LABELS "integration" TIMEOUT 90 ENVIRONMENT "${_eq_env}" RUN_SERIAL TRUE)
endif()
