# Tests of digitus-finger and digitus-trajectory (docs/finger-node.md, docs/trajectory-node.md).
# Unit tests drive the node classes over the fake bus; the multi-process test runs the real
# executables with a stand-in hand on domain ids 130..159, loopback only.
digitus_add_catch_test(test_nodes_control
  SOURCES test_finger_channel.cpp test_finger_node.cpp test_trajectory_node.cpp
  LIBS digitus::finger digitus::trajectory_node
  LABELS unit)
# Own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_nodes_control_no_alloc
  SOURCES test_no_alloc.cpp
  LIBS digitus_test_alloc digitus::finger digitus::trajectory_node
  LABELS unit)

add_executable(digitus-test-hand stand_in_hand.cpp)
target_link_libraries(digitus-test-hand PRIVATE
  digitus::node_runtime digitus::bus digitus::controller digitus::plant_sim digitus::warnings)

if(NOT (DIGITUS_WITH_FASTDDS AND DIGITUS_WITH_CYCLONEDDS))
  message(STATUS "nodes_control: multi-process tests need both vendors; only unit tests added")
  return()
endif()
set(_env "FINGER=$<TARGET_FILE:digitus-finger>;TRAJECTORY=$<TARGET_FILE:digitus-trajectory>;HAND=$<TARGET_FILE:digitus-test-hand>")
# digitus_ctl_stack_test(<name> <domain id 130..159> <controller vendor> <hand vendor>)
function(digitus_ctl_stack_test name domain vctl vhand)
  add_test(NAME ${name} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_stack.sh ${domain} ${vctl} ${vhand})
  set_tests_properties(${name} PROPERTIES LABELS "integration" TIMEOUT 90 ENVIRONMENT "${_env}")
endfunction()
# The finger follows the script: trajectory + finger (all six) + stand-in hand, lockstep.
digitus_ctl_stack_test(nodes_control_script_cyclonedds 131 cyclonedds cyclonedds)
digitus_ctl_stack_test(nodes_control_script_fastdds 132 fastdds fastdds)
digitus_ctl_stack_test(nodes_control_script_mixed 133 fastdds cyclonedds)
# Kill -9 of the trajectory node in wall mode: the controllers hold and flag, no motion spike.
add_test(NAME nodes_control_kill_trajectory
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_kill_trajectory.sh 140 cyclonedds)
set_tests_properties(nodes_control_kill_trajectory PROPERTIES
                     LABELS "integration" TIMEOUT 90 ENVIRONMENT "${_env}")
