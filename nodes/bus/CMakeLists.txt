# digitus::bus — typed pub/sub over Fast DDS | Cyclone DDS | an in-process fake (docs/bus.md).
digitus_add_library(bus
  SOURCES
    src/participant.cpp
    src/qos.cpp
    src/status.cpp
    src/topics.cpp
    src/json.cpp
    src/fake_backend.cpp
  PUBLIC digitus::common nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads)
if(DIGITUS_WITH_FASTDDS)
  target_sources(digitus_bus PRIVATE src/fastdds_backend.cpp)
  target_link_libraries(digitus_bus PRIVATE digitus::idl_fastdds)
  target_compile_definitions(digitus_bus PRIVATE DIGITUS_BUS_HAS_FASTDDS)
endif()
if(DIGITUS_WITH_CYCLONEDDS)
  target_sources(digitus_bus PRIVATE src/cyclonedds_backend.cpp)
  target_link_libraries(digitus_bus PRIVATE digitus::idl_cyclonedds)
  target_compile_definitions(digitus_bus PRIVATE DIGITUS_BUS_HAS_CYCLONEDDS)
  # DDS Security plugins (docs/security.md): Debian ships them in libddsc0debian/, outside the
  # loader's path, so the adapter names them by full path. Not found: --security is an error.
  find_library(DIGITUS_CYCLONEDDS_SECURITY_AUTH NAMES dds_security_auth
               PATH_SUFFIXES libddsc0debian cyclonedds)
  set(_sec_dir "")
  if(DIGITUS_CYCLONEDDS_SECURITY_AUTH)
    get_filename_component(_sec_dir "${DIGITUS_CYCLONEDDS_SECURITY_AUTH}" DIRECTORY)
  endif()
  target_compile_definitions(digitus_bus PRIVATE
    DIGITUS_CYCLONEDDS_SECURITY_LIBDIR="${_sec_dir}")
endif()
