# digitus::bus — typed pub/sub over Fast DDS | Cyclone DDS | an in-process fake (docs/bus.md).
add_library(digitus_bus
  src/participant.cpp
  src/qos.cpp
  src/status.cpp
  src/topics.cpp
  src/json.cpp
  src/fake_backend.cpp)
add_library(digitus::bus ALIAS digitus_bus)
target_include_directories(digitus_bus PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_bus
  PUBLIC digitus::common nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
  PRIVATE digitus::warnings)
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
install(TARGETS digitus_bus EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
