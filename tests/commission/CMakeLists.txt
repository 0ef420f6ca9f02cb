# digitus-commission tests (docs/commissioning.md). Unit: the pure parts. Integration: the
# real digitus-commission driving the simulated hand side (plant + gateway, lockstep) through
# the bus, domain ids 210..216 (not used elsewhere: grep the tests' CMakeLists for ranges).
digitus_add_catch_test(test_commission
  SOURCES test_commission_experiment.cpp
  LIBS digitus::commission digitus::sim digitus::plant_sim
  LABELS unit)
# digitus-finger's model reload and standing aside, over the fake bus.
digitus_add_catch_test(test_commission_reload
  SOURCES test_model_reload.cpp
  LIBS digitus::finger
  LABELS unit)

# Multi-process: digitus-commission on the simulated hand side (lockstep), then the seed ramp
# on the commissioned model; an e-stop during the experiment. One domain id each.
add_executable(test_commission_stack test_commission_stack.cpp)
target_link_libraries(test_commission_stack PRIVATE Catch2::Catch2WithMain digitus::warnings
                      digitus::bus digitus::sim digitus::controller digitus::plant_sim
                      nlohmann_json::nlohmann_json)
target_compile_definitions(test_commission_stack PRIVATE
  DIGITUS_BINARY_DIR="${CMAKE_BINARY_DIR}" DIGITUS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(DIGITUS_WITH_CYCLONEDDS AND TARGET digitus-commission AND TARGET digitus-plant AND
   TARGET digitus-gateway)
  set(_env "COMMISSION=$<TARGET_FILE:digitus-commission>;PLANT=$<TARGET_FILE:digitus-plant>;GATEWAY=$<TARGET_FILE:digitus-gateway>")
  if(TARGET digitus-sim AND TARGET digitus-finger AND TARGET digitus-trajectory)
    string(APPEND _env ";SIM=$<TARGET_FILE:digitus-sim>;FINGER=$<TARGET_FILE:digitus-finger>;TRAJECTORY=$<TARGET_FILE:digitus-trajectory>")
  endif()
  add_test(NAME commission_stack_index
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 210
                   $<TARGET_FILE:test_commission_stack>
                   "the commissioned index finger agrees with the offline identification and its seed ramp on the stack with the offline one")
  add_test(NAME commission_estop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 211
                   $<TARGET_FILE:test_commission_stack>
                   "an e-stop during the experiment aborts it with duty 0 and says so")
  if(TARGET digitus-sim AND TARGET digitus-finger AND TARGET digitus-trajectory)
    add_test(NAME commission_join
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 212
                     $<TARGET_FILE:test_commission_stack>
                     "joining a running stack the controller stands aside and then reloads the commissioned model")
    add_test(NAME commission_model_command
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 214
                     $<TARGET_FILE:test_commission_stack>
                     "a bus command reloads a good model bumplessly and refuses an unstable one")
    set_tests_properties(commission_model_command PROPERTIES LABELS integration TIMEOUT 120
      ENVIRONMENT "${_env}" SKIP_REGULAR_EXPRESSION "SKIPPED: ")
    set_tests_properties(commission_join PROPERTIES LABELS integration TIMEOUT 240
      ENVIRONMENT "${_env}" SKIP_REGULAR_EXPRESSION "SKIPPED: ")
    digitus_label_needs(integration digitus-sim digitus-finger digitus-trajectory)
  endif()
  if(TARGET digitus-hand-emulator)
    # The emulated Ability Hand's hand side (deploy/manifests/ability-hand-emulated.yaml).
    add_test(NAME commission_ability_hand
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 215
                     $<TARGET_FILE:test_commission_stack>
                     "the emulated Ability Hand's index finger is commissioned through the stack")
    # Wall clock: alone under ctest -j (a lockstep stack at SCHED_FIFO beside it leaves the
    # pty's normal-priority kernel work almost no CPU: docs/hardware.md "Link budget").
    # It was labelled `unstable` (out of CI) while 1 run in 12 failed: the gateway put the
    # finger SAFE (deadline) during the recording, its process slowed (17.7 ms of CPU over one
    # 10 ms tick in its flight recorder; the cause was not proven). The test now runs the
    # commissioner with --safe-retries 2 (such a posture is recorded again, docs/commissioning.md
    # "Safety"); 15 of 15 quiet and 10 of 10 with two busy loops passed after (2026-12-18).
    set_tests_properties(commission_ability_hand PROPERTIES LABELS integration TIMEOUT 120
      ENVIRONMENT "${_env};EMULATOR=$<TARGET_FILE:digitus-hand-emulator>"
      SKIP_REGULAR_EXPRESSION "SKIPPED: " RUN_SERIAL TRUE)
    digitus_label_needs(integration digitus-hand-emulator)
  endif()
  add_test(NAME commission_safe_abort
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 213
                   $<TARGET_FILE:test_commission_stack>
                   "a SAFE transition of the commissioned finger aborts the experiment")
  add_test(NAME commission_safe_retry
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_commission.sh 216
                   $<TARGET_FILE:test_commission_stack>
                   "a SAFE transition during recording records the posture again")
  set_tests_properties(commission_stack_index commission_estop commission_safe_abort
                       commission_safe_retry PROPERTIES
    LABELS integration TIMEOUT 240 ENVIRONMENT "${_env}" SKIP_REGULAR_EXPRESSION "SKIPPED: ")
  digitus_label_needs(integration test_commission_stack digitus-commission digitus-plant
                      digitus-gateway)
endif()
