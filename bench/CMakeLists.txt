# Benchmark programs. They print their figures (--json); they are never tests.
add_library(digitus_bench_harness INTERFACE)
add_library(digitus::bench_harness ALIAS digitus_bench_harness)
target_include_directories(digitus_bench_harness INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/harness)
target_link_libraries(digitus_bench_harness INTERFACE nlohmann_json::nlohmann_json)

add_subdirectory(control)
add_subdirectory(plant)
add_subdirectory(trajectory)
add_subdirectory(ident)
add_subdirectory(bus)
add_subdirectory(intent)
add_subdirectory(stack)
add_subdirectory(hand)
