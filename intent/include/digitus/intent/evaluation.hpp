#pragma once
// Classification metrics: confusion matrix (rows true, columns predicted), accuracy, macro F1.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace digitus::intent {

struct Metrics {
  std::vector<int> classes;   ///< label of each row/column
  Eigen::MatrixXi confusion;  ///< [true][predicted] counts
  double accuracy = 0.0;
  double macro_f1 = 0.0;  ///< unweighted mean of per-class F1 (a class with no support and
                          ///< no prediction is left out of the mean)
};

/// truth and predicted hold labels from `classes`; a label outside it throws DataError.
Metrics evaluate(const Eigen::VectorXi& truth, const Eigen::VectorXi& predicted,
                 const std::vector<int>& classes);
/// A fixed-width text table of the confusion matrix.
std::string confusion_text(const Metrics& m);

}  // namespace digitus::intent
