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
endif()
