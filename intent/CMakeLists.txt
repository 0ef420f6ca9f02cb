# The intent core: EMG windowing and features, grasp classifiers (LDA, SVM, RF, MLP, k-NN),
# post-processing, the gesture -> grasp map, the synthetic EMG generator and the per-window
# pipeline a node wraps. Eigen, nlohmann-json and yaml-cpp only: no DDS, no clocks, no threads.
digitus_add_library(intent
  SOURCES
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
  PUBLIC digitus::common Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
install(FILES config/gesture_grasp_map.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/digitus)
