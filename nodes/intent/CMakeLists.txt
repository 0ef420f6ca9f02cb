# digitus-intent: IntentPipeline per EMG window -> GraspIntent (exclusive ownership).
add_library(digitus_intent_node src/intent_node.cpp)
add_library(digitus::intent_node ALIAS digitus_intent_node)
target_include_directories(digitus_intent_node PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_intent_node
  PUBLIC digitus::node_runtime digitus::intent
  PRIVATE digitus::warnings)
add_executable(digitus-intent src/main.cpp)
target_link_libraries(digitus-intent PRIVATE digitus::intent_node digitus::warnings)
# The source tree's map for a build-tree run; the installed copy lives in share/digitus.
target_compile_definitions(digitus-intent PRIVATE
  DIGITUS_DEFAULT_GRASP_MAP="${PROJECT_SOURCE_DIR}/intent/config/gesture_grasp_map.yaml")
install(TARGETS digitus_intent_node digitus-intent EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
