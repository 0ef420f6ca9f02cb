# Label cross (docs/deploy.md): the aarch64 digitus-finger under qemu-user against native
# nodes. The test configures and builds its own aarch64 tree (only digitus-finger) and skips
# (77) without the cross toolchain (deploy/install-cross.sh). Domains 190, 191.
if(TARGET digitus-launch AND TARGET digitus-plant AND TARGET digitus-gateway AND
   TARGET digitus-trajectory AND TARGET digitus-sim)
  add_test(NAME cross_finger_qemu_cyclonedds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cross.sh 190 cyclonedds)
  add_test(NAME cross_finger_qemu_fastdds
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_cross.sh 191 fastdds)
  set_tests_properties(cross_finger_qemu_cyclonedds cross_finger_qemu_fastdds PROPERTIES
    LABELS cross TIMEOUT 900 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
    ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR};LAUNCH=$<TARGET_FILE:digitus-launch>;DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  digitus_label_needs(cross digitus-launch digitus-plant digitus-gateway digitus-trajectory
                      digitus-sim)
endif()
