# digitus-intent: IntentPipeline per EMG window -> GraspIntent (exclusive ownership).
digitus_add_library(intent_node
  SOURCES src/intent_node.cpp
  PUBLIC digitus::node_runtime digitus::intent)
add_executable(digitus-intent src/main.cpp)
target_link_libraries(digitus-intent PRIVATE digitus::intent_node digitus::warnings)
# The source tree's map for a build-tree run; the installed copy lives in share/digitus.
target_compile_definitions(digitus-intent PRIVATE
  DIGITUS_DEFAULT_GRASP_MAP="${PROJECT_SOURCE_DIR}/intent/config/gesture_grasp_map.yaml")
install(TARGETS digitus-intent EXPORT digitusTargets)
