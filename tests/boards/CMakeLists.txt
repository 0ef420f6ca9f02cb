# Deploying across boards (docs/deploy.md). deploy_emit_verify (label deploy): one board's files
# from two-board.yaml, --install under a root, systemd-analyze verify on the units.
if(TARGET digitus-launch)
  set(_pki "")  # with digitus-pki, the security credentials in the emitted files are checked too
  if(TARGET digitus-pki)
    set(_pki ";PKI=$<TARGET_FILE:digitus-pki>")
  endif()
  add_test(NAME deploy_emit_verify COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/emit_verify.sh)
  set_tests_properties(deploy_emit_verify PROPERTIES LABELS deploy TIMEOUT 60
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}${_pki}")
  digitus_label_needs(deploy digitus-launch)
endif()

# nfq_delay: the degraded link's added delay through NFQUEUE (netem is not in these kernels);
# libnetfilter-queue-dev from deploy/install-deps.sh. Without it the test says it adds none.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(NETFILTER_QUEUE QUIET IMPORTED_TARGET libnetfilter_queue)
endif()
set(_nfq "")
if(NETFILTER_QUEUE_FOUND AND TARGET digitus::bench_harness)  # its figures: bench::summarize
  add_executable(nfq_delay nfq_delay.cpp)
  target_link_libraries(nfq_delay PRIVATE PkgConfig::NETFILTER_QUEUE digitus::bench_harness
                        digitus::warnings)
  set(_nfq ";NFQ_DELAY=$<TARGET_FILE:nfq_delay>")
else()
  message(STATUS "libnetfilter_queue (or the bench harness) not found: boards_two_board_netns "
                 "adds no delay (deploy/install-deps.sh installs libnetfilter-queue-dev)")
endif()

# boards_two_board_netns (label boards, root, RUN_SERIAL): two-board.yaml across two network
# namespaces from the emitted files: clean link, 5 % loss + 2 ms delay, the forearm board
# killed. Domain 192.
if(TARGET digitus-launch AND TARGET digitus-plant AND TARGET digitus-gateway AND
   TARGET digitus-finger AND TARGET digitus-trajectory AND TARGET digitus-intent AND
   TARGET digitus-emg-source AND TARGET digitus-sim AND TARGET digitus-train)
  add_test(NAME boards_two_board_netns COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_boards.sh 192)
  set_tests_properties(boards_two_board_netns PROPERTIES LABELS boards TIMEOUT 400 RUN_SERIAL TRUE
    SKIP_RETURN_CODE 77
    ENVIRONMENT "LAUNCH=$<TARGET_FILE:digitus-launch>;BUILD_DIR=${PROJECT_BINARY_DIR};DIGITUS_SOURCE_DIR=${PROJECT_SOURCE_DIR}${_nfq}")
  if(TARGET nfq_delay)
    digitus_label_needs(boards nfq_delay)
  endif()
  digitus_label_needs(boards digitus-launch digitus-plant digitus-gateway digitus-finger
                      digitus-trajectory digitus-intent digitus-emg-source digitus-sim digitus-train)
endif()
