# digitus-train: train and evaluate the grasp classifiers on recorded EMG (docs/intent.md).
add_executable(digitus-train main.cpp)
target_link_libraries(digitus-train PRIVATE digitus::intent CLI11::CLI11 digitus::warnings)
install(TARGETS digitus-train EXPORT digitusTargets)
