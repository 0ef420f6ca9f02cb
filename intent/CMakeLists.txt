# The intent core: EMG windowing and features, grasp classifiers (LDA, SVM, RF, MLP, k-NN),
# post-processing, the gesture -> grasp map, the synthetic EMG generator and the per-window
# pipeline a node wraps. Eigen, nlohmann-json and yaml-cpp only: no DDS, no clocks, no threads.
add_library(digitus_intent
  src/window.cpp
  src/features.cpp
  src/classifier.cpp
  src/lda.cpp
  src/svm.cpp
  src/random_forest.cpp
  src/mlp.cpp
  src/knn.cpp
  src/model_file.cpp
  src/postprocess.cpp
  src/pipeline.cpp
  src/grasp_map.cpp
  src/synthetic.cpp
  src/recording.cpp
  src/evaluation.cpp
  src/training.cpp
)
add_library(digitus::intent ALIAS digitus_intent)
target_include_directories(digitus_intent PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(digitus_intent
  PUBLIC digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE digitus::warnings yaml-cpp)
install(TARGETS digitus_intent EXPORT digitusTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES config/gesture_grasp_map.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus)
