# DDS Security (docs/security.md). Every scenario runs the real executables, each on its own
# domain id (221..230: the last ids DDS Security documents may name, Cyclone's parser stops at
# 230), loopback only, in a private network namespace when root. A scenario exits 77
# (SKIPPED) only when a vendor's security plugins are missing.

# The manifest's security: block and the launcher's --security flags (no processes).
if(TARGET digitus_launch)
  digitus_add_catch_test(test_security_manifest
    SOURCES test_security_manifest.cpp
    LIBS digitus::launch
    LABELS "unit;security")
endif()

if(NOT (DIGITUS_WITH_CYCLONEDDS AND DIGITUS_WITH_FASTDDS))
  return()
endif()

# digitus-pki alone (no DDS): the documents and certificates checked with openssl itself.
if(TARGET digitus-pki)
  add_test(NAME security_pki
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_pki.sh)
  set_tests_properties(security_pki PROPERTIES LABELS "security" TIMEOUT 60 SKIP_RETURN_CODE 77
    ENVIRONMENT "PKI=$<TARGET_FILE:digitus-pki>;SOURCE_DIR=${PROJECT_SOURCE_DIR};BUILD_DIR=${PROJECT_BINARY_DIR}")
endif()

if(NOT (TARGET digitus-pki AND TARGET digitus-plant AND TARGET digitus-gateway AND
        TARGET digitus-stack-commander AND TARGET digitus-topic))
  return()
endif()
set(_env "PKI=$<TARGET_FILE:digitus-pki>" "PLANT=$<TARGET_FILE:digitus-plant>"
         "GATEWAY=$<TARGET_FILE:digitus-gateway>" "COMMANDER=$<TARGET_FILE:digitus-stack-commander>"
         "TOPIC_TOOL=$<TARGET_FILE:digitus-topic>")
if(TARGET digitus-launch)
  list(APPEND _env "LAUNCH=$<TARGET_FILE:digitus-launch>" "BUILD_DIR=${PROJECT_BINARY_DIR}")
endif()

# digitus_security_test(<name> <domain id 221..230> <scenario> <vendor A> [<vendor B>])
function(digitus_security_test name domain)
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_security.sh ${domain} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "security;integration" TIMEOUT 150
                       SKIP_RETURN_CODE 77 ENVIRONMENT "${_env}")
endfunction()

digitus_security_test(security_intruder_fastdds 221 intruder fastdds)
digitus_security_test(security_intruder_cyclonedds 222 intruder cyclonedds)
digitus_security_test(security_wrongrole_fastdds 223 wrongrole fastdds)
digitus_security_test(security_wrongrole_cyclonedds 224 wrongrole cyclonedds)
digitus_security_test(security_revoked_fastdds 225 revoked fastdds)
digitus_security_test(security_revoked_cyclonedds 226 revoked cyclonedds)
# Across vendors: plant + gateway on the first, controller and reader on the second.
digitus_security_test(security_cross_fastdds_to_cyclonedds 227 cross fastdds cyclonedds)
digitus_security_test(security_cross_cyclonedds_to_fastdds 228 cross cyclonedds fastdds)
# The whole hand secured through digitus-launch (wall clock: serial, as launch_hand-wall-*).
if(TARGET digitus-launch AND TARGET digitus-finger AND TARGET digitus-trajectory AND
   TARGET digitus-sim)
  digitus_security_test(security_stack_fastdds 229 stack fastdds)
  digitus_security_test(security_stack_cyclonedds 230 stack cyclonedds)
  set_tests_properties(security_stack_fastdds security_stack_cyclonedds PROPERTIES RUN_SERIAL TRUE)
endif()
