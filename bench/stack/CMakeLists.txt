# The whole stack in wall mode at 100 Hz and 1 kHz, hand-wall and hand-emg (issue 10's
# benchmark). Not a test: it runs 4 x 60 s and prints figures. `cmake --build --preset default
# --target bench-stack`, or `bash bench/stack/bench_stack.sh [--load 2] build 60`.
add_custom_target(bench-stack
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_stack.sh ${PROJECT_BINARY_DIR} 60
  USES_TERMINAL
  COMMENT "60 s of the whole stack per case: hand-wall and hand-emg, 100 Hz and 1 kHz")
add_dependencies(bench-stack digitus-launch digitus-plant digitus-gateway digitus-finger
                 digitus-trajectory digitus-sim digitus-intent digitus-emg-source digitus-train)
