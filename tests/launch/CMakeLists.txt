# digitus-launch tests (docs/launch.md). Unit: manifest, supervisor (stand-in processes:
# sleep, a crashing script, a SIGTERM-ignoring script), monitor over the fake bus.
# Integration: the real digitus-launch with stand-ins and digitus-bus-probe writers on a real
# bus, isolated like the bus tests; domain ids 160..189.
# Incidents: the flight recorder's lines (digitus::node_runtime) joined by IncidentLog.
digitus_add_catch_test(test_launch
  SOURCES test_launch_manifest.cpp test_launch_supervisor.cpp test_launch_monitor.cpp
          test_launch_incidents.cpp
  LIBS digitus::launch digitus::bus digitus::node_runtime digitus_test_support
  LABELS unit)

if(TARGET digitus-bus-probe AND DIGITUS_WITH_CYCLONEDDS AND DIGITUS_WITH_FASTDDS)
  add_test(NAME launch_standins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 160 standins)
  add_test(NAME launch_sigint COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 161 sigint)
  add_test(NAME launch_monitor_bus COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 162 monitor)
  set_tests_properties(launch_standins launch_sigint launch_monitor_bus PROPERTIES
    LABELS integration TIMEOUT 60
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;PROBE=$<TARGET_FILE:digitus-bus-probe>;PLOT_RUN=$<TARGET_FILE:digitus-plot-run>;DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
# Real time per manifest entry (docs/realtime.md): no child inherits the launcher's policy,
# and every thread of a node, the vendor's too, runs at the node's setting; per vendor.
if(TARGET digitus-plant)
  set(_rt_dom 170)
  foreach(_v cyclonedds fastdds)
    add_test(NAME launch_realtime_${_v}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh ${_rt_dom} realtime-${_v})
    set_tests_properties(launch_realtime_${_v} PROPERTIES LABELS integration TIMEOUT 60
      ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;PLANT=$<TARGET_FILE:digitus-plant>")
    math(EXPR _rt_dom "${_rt_dom} + 1")
  endforeach()
endif()

# The real stack through the shipped manifests, once the node executables are in this build
# (they come from the node branches): six DoF, the scripted grasp sequence, tolerances as
# arguments (rmse, max |e| in deg). Lockstep is deterministic: tight; wall mode runs on a
# shared 2-core machine: looser tracking, but no SAFE transition and no deadline miss that a
# machine stall does not explain (run_launch.sh).
if(TARGET digitus-plant AND TARGET digitus-gateway AND TARGET digitus-finger AND
   TARGET digitus-trajectory AND TARGET digitus-sim AND TARGET digitus-launch)
  # name domain max_rmse max_abs_error max_safe_transitions
  set(_stack "hand-lockstep-fastdds 163 2.0 6.0 0" "hand-lockstep-cyclonedds 164 2.0 6.0 0"
             "hand-wall-fastdds 165 4.0 20.0 0" "hand-wall-cyclonedds 166 4.0 20.0 0")
  if(TARGET digitus-intent AND TARGET digitus-emg-source AND TARGET digitus-train)
    # The intent-driven runs (two-board.yaml mixed vendors, hand-emg.yaml one vendor) also
    # assert that intent_to_command and intent_to_motion were measured.
    list(APPEND _stack "hand-split-mixed 167 4.0 20.0 0" "hand-emg-fastdds 168 4.0 20.0 0")
  endif()
  foreach(_s IN LISTS _stack)
    separate_arguments(_a UNIX_COMMAND "${_s}")
    list(GET _a 0 _name)
    list(GET _a 1 _dom)
    list(GET _a 2 _rmse)
    list(GET _a 3 _err)
    list(GET _a 4 _safe)
    add_test(NAME launch_${_name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh ${_dom} ${_name} ${_rmse} ${_err} ${_safe})
    set_tests_properties(launch_${_name} PROPERTIES LABELS integration TIMEOUT 90
      ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
    if(NOT _name MATCHES "lockstep")
      # Real time on 2 shared cores: a wall-clock run beside other tests misses deadlines
      # that it would not miss alone (seen: every finger SAFE twice under ctest -j2).
      set_tests_properties(launch_${_name} PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endif()

# deploy/manifests/ability-hand-emulated.yaml: the stack on digitus-hand-emulator through the
# gateway's ability-hand backend (docs/hardware.md); the wall-clock bounds of the simulated plant.
if(TARGET digitus-gateway AND TARGET digitus-finger AND TARGET digitus-trajectory AND
   TARGET digitus-sim AND TARGET digitus-launch AND TARGET digitus-hand-emulator)
  add_test(NAME launch_hand-ability-cyclonedds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 169 hand-ability-cyclonedds 4.0 20.0 0)
  set_tests_properties(launch_hand-ability-cyclonedds PROPERTIES LABELS integration TIMEOUT 90
    RUN_SERIAL TRUE
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  # Machine stalls on purpose (tests/support/freeze_nodes.py): every node stopped for 14 ms
  # (longer than Ts, shorter than the 2 Ts deadline), ten times; the launcher's stall watch does
  # not see them, so nothing is excused: 0 SAFE transitions, at most two misses per freeze.
  # CI once went SAFE on one 7.7 ms stall, before a late command counted as the answer to its
  # tick (docs/gateway.md; the unit test "a late command answers its tick" is the exact case).
  foreach(_f "hand-ability-cyclonedds 171" "hand-wall-fastdds 172")
    separate_arguments(_a UNIX_COMMAND "${_f}")
    list(GET _a 0 _name)
    list(GET _a 1 _dom)
    add_test(NAME launch_freeze_${_name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh ${_dom} ${_name} 4.0 20.0 0)
    set_tests_properties(launch_freeze_${_name} PROPERTIES LABELS integration TIMEOUT 90
      RUN_SERIAL TRUE
      ENVIRONMENT "FREEZE_MS=14;LAUNCH=$<TARGET_FILE:digitus-launch>;BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()

# The gateway's CPU watch (run_launch.sh cpustop-*): hand-wall.yaml at 1 kHz with CPU 1, the
# controllers', taken 8 times for 4 ms at SCHED_FIFO 99 (tests/support/stop_cpu.py); without
# the watch the gateway goes SAFE by deadline, with it at most a quarter as often and never
# outside machine stalls (run_launch.sh says why not 0). Root only (77: skipped).
# Labelled `unstable` only (out of the default preset and of `-L integration`, docs/testing.md)
# since 2026-12-25: the host's own vCPU stops of 10-56 ms, some runs many of them, go SAFE by
# design, and the test cannot tell them from its own 4 ms stops (with the watch 0, 0, 18 and 72
# deadline SAFE in four quiet runs against 54-102 without it).
if(TARGET digitus-plant AND TARGET digitus-gateway AND TARGET digitus-finger AND
   TARGET digitus-trajectory AND TARGET digitus-sim AND TARGET digitus-launch)
  add_test(NAME launch_cpustop-cyclonedds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_launch.sh 173 cpustop-cyclonedds)
  set_tests_properties(launch_cpustop-cyclonedds PROPERTIES LABELS unstable TIMEOUT 120
    RUN_SERIAL TRUE SKIP_RETURN_CODE 77
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# deploy/systemd: the unit template, instantiated, passes systemd-analyze verify (the node's
# real-time setting comes from its args, docs/realtime.md); skipped (77) without systemd.
add_test(NAME systemd_units_verify
  COMMAND sh -c "command -v systemd-analyze >/dev/null || { echo 'SKIP: no systemd-analyze'; exit 77; }; d=$(mktemp -d) && cp '${PROJECT_SOURCE_DIR}/deploy/systemd/digitus@.service' \"$d/digitus@gateway.service\" && cp '${PROJECT_SOURCE_DIR}/deploy/systemd/digitus.target' \"$d/\" && out=$(systemd-analyze verify \"$d/digitus@gateway.service\" 2>&1); rc=$?; rm -rf \"$d\"; echo \"$out\"; [ $rc -eq 0 ] && [ -z \"$out\" ]")
set_tests_properties(systemd_units_verify PROPERTIES LABELS unit SKIP_RETURN_CODE 77)
