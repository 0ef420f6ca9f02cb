#include "digitus/intent/evaluation.hpp"

#include <algorithm>
#include <cstdio>

#include "digitus/common/error.hpp"

namespace digitus::intent {

Metrics evaluate(const Eigen::VectorXi& truth, const Eigen::VectorXi& predicted,
                 const std::vector<int>& classes) {
  if (truth.size() != predicted.size()) {
    throw DataError("evaluate: " + std::to_string(truth.size()) + " true labels but " +
                    std::to_string(predicted.size()) + " predictions");
  }
  const auto index = [&](int label) {
    const auto it = std::find(classes.begin(), classes.end(), label);
    if (it == classes.end()) {
      throw DataError("evaluate: label " + std::to_string(label) +
                      " is not one of the model's classes");
    }
    return static_cast<Eigen::Index>(it - classes.begin());
  };
  Metrics m;
  m.classes = classes;
  const auto k = static_cast<Eigen::Index>(classes.size());
  m.confusion = Eigen::MatrixXi::Zero(k, k);
  for (Eigen::Index i = 0; i < truth.size(); ++i)
    m.confusion(index(truth[i]), index(predicted[i]))++;
  const double total = m.confusion.sum();
  m.accuracy = total > 0 ? m.confusion.trace() / total : 0.0;
  double f1_sum = 0.0;
  int counted = 0;
  for (Eigen::Index c = 0; c < k; ++c) {
    const double tp = m.confusion(c, c);
    const double support = m.confusion.row(c).sum();
    const double pred = m.confusion.col(c).sum();
    if (support == 0 && pred == 0) continue;
    f1_sum += (support + pred) > 0 ? 2.0 * tp / (support + pred) : 0.0;  // F1 = 2TP/(2TP+FP+FN)
    ++counted;
  }
  m.macro_f1 = counted ? f1_sum / counted : 0.0;
  return m;
}

std::string confusion_text(const Metrics& m) {
  std::string s = "true\\pred";
  char buf[32];
  for (int c : m.classes) {
    std::snprintf(buf, sizeof buf, "%7d", c);
    s += buf;
  }
  s += '\n';
  for (Eigen::Index r = 0; r < m.confusion.rows(); ++r) {
    std::snprintf(buf, sizeof buf, "%9d", m.classes[static_cast<std::size_t>(r)]);
    s += buf;
    for (Eigen::Index c = 0; c < m.confusion.cols(); ++c) {
      std::snprintf(buf, sizeof buf, "%7d", m.confusion(r, c));
      s += buf;
    }
    s += '\n';
  }
  return s;
}

}  // namespace digitus::intent
