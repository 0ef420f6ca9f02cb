include(${PROJECT_SOURCE_DIR}/cmake/DigitusTesting.cmake)

add_subdirectory(support)

add_subdirectory(cli)
add_subdirectory(common)
add_subdirectory(controller)
add_subdirectory(plant_sim)
add_subdirectory(trajectory)
add_subdirectory(sim)
add_subdirectory(ident)
add_subdirectory(bus)
add_subdirectory(intent)
add_subdirectory(nodes_control)
add_subdirectory(nodes_intent)
add_subdirectory(stack)
add_subdirectory(hand)
add_subdirectory(launch)
add_subdirectory(commission)
add_subdirectory(security)
add_subdirectory(runtime)
add_subdirectory(fuzz)
add_subdirectory(boards)
add_subdirectory(package)
add_subdirectory(cross)

# A Catch2 test name with ';' is split by CMake's list handling in catch_discover_tests: each
# half matches no test case and "passes" without running anything (ten such tests never ran
# until issue 10 found them). This guards every test source.
add_test(NAME catch_test_names_have_no_semicolon
  COMMAND sh -c "! grep -rnE 'TEST_CASE\\(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}' --include=*.cpp"
)
set_tests_properties(catch_test_names_have_no_semicolon PROPERTIES LABELS unit)
