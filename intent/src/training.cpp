#include "digitus/intent/training.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <set>

#include "digitus/common/error.hpp"

namespace digitus::intent {

ChannelScale fit_channel_scale(const std::vector<Recording>& recs, int drop_label) {
  if (recs.empty()) throw DataError("no training recordings");
  const int ch = recs.front().channels();
  Eigen::VectorXd sum2 = Eigen::VectorXd::Zero(ch);
  double n = 0;
  for (const auto& r : recs) {
    if (r.channels() != ch) {
      throw DataError(r.source + ": " + std::to_string(r.channels()) + " channels, expected " +
                      std::to_string(ch));
    }
    for (Eigen::Index i = 0; i < r.rows(); ++i) {
      if (r.labels[i] == drop_label) continue;
      sum2 += r.samples.row(i).transpose().cwiseAbs2();
      n += 1;
    }
  }
  ChannelScale s;
  s.scale = Eigen::VectorXd::Ones(ch);
  for (int c = 0; c < ch; ++c) {
    const double rms = n > 0 ? std::sqrt(sum2[c] / n) : 0.0;
    if (rms > 0.0) s.scale[c] = 1.0 / rms;
  }
  return s;
}

FeatureData featurize(const std::vector<Recording>& recs, const WindowConfig& window,
                      const FeatureExtractor& fx, const ChannelScale& scale, int drop_label) {
  window.validate();
  std::vector<std::pair<const Recording*, Eigen::Index>> starts;
  std::vector<int> labels, segment, position;
  int seg_index = 0;
  for (const auto& r : recs) {
    if (r.channels() != fx.channels()) {
      throw DataError(r.source + ": " + std::to_string(r.channels()) +
                      " channels, the model uses " + std::to_string(fx.channels()));
    }
    for (const auto& seg : label_segments(r.labels)) {
      if (seg.label == drop_label) continue;
      int pos = 0;
      for (Eigen::Index s : window_starts(seg, window)) {
        starts.emplace_back(&r, s);
        labels.push_back(seg.label);
        segment.push_back(seg_index);
        position.push_back(pos++);
      }
      ++seg_index;
    }
  }
  FeatureData d;
  d.x.resize(static_cast<Eigen::Index>(starts.size()), fx.size());
  const auto nw = static_cast<Eigen::Index>(labels.size());
  d.labels = Eigen::Map<Eigen::VectorXi>(labels.data(), nw);
  d.segment = Eigen::Map<Eigen::VectorXi>(segment.data(), nw);
  d.position = Eigen::Map<Eigen::VectorXi>(position.data(), nw);
  Window w(window.length, fx.channels());
  Eigen::VectorXd f(fx.size());
  for (std::size_t i = 0; i < starts.size(); ++i) {
    w = starts[i].first->samples.middleRows(starts[i].second, window.length);
    if (scale.scale.size() == w.cols()) w = w * scale.scale.asDiagonal();
    fx.extract(w, f);
    d.x.row(static_cast<Eigen::Index>(i)) = f.transpose();
  }
  return d;
}

IntentModel fit_model(const FeatureData& data, const TrainOptions& opt, const ChannelScale& scale) {
  if (data.x.rows() == 0) {
    throw DataError("no training windows: the recordings have no labelled segment of at least " +
                    std::to_string(opt.window.length) + " samples");
  }
  IntentModel m;
  m.window = opt.window;
  m.feature_set = opt.feature_set;
  m.feature_params = opt.feature_params;
  m.channel_scale = scale;
  const std::set<int> cls(data.labels.data(), data.labels.data() + data.labels.size());
  m.classes.assign(cls.begin(), cls.end());
  if (m.classes.size() < 2) throw DataError("training data holds fewer than 2 classes");
  // z-score per feature (a constant feature keeps std 1).
  m.feature_mean = data.x.colwise().mean().transpose();
  m.feature_std.resize(data.x.cols());
  for (Eigen::Index c = 0; c < data.x.cols(); ++c) {
    const double v = (data.x.col(c).array() - m.feature_mean[c]).square().mean();
    m.feature_std[c] = v > 1e-24 ? std::sqrt(v) : 1.0;
  }
  Eigen::MatrixXd z = data.x;
  m.standardise(z);
  Eigen::VectorXi y(data.labels.size());
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    y[i] = static_cast<int>(std::lower_bound(m.classes.begin(), m.classes.end(), data.labels[i]) -
                            m.classes.begin());
  }
  m.classifier = make_classifier(opt.classifier, opt.seed);
  m.classifier->train(z, y, static_cast<int>(m.classes.size()));
  m.provenance = {{"training_windows", data.x.rows()}, {"seed", opt.seed}};
  m.validate();
  return m;
}

IntentModel train_model(const std::vector<Recording>& recs, const TrainOptions& opt) {
  opt.window.validate();
  if (recs.empty()) throw DataError("no training recordings");
  TrainOptions o = opt;
  o.window.channels = recs.front().channels();
  const ChannelScale scale =
      o.normalise_channels ? fit_channel_scale(recs, o.drop_label) : ChannelScale{};
  const FeatureExtractor fx(parse_feature_set(o.feature_set), o.window.channels, o.feature_params);
  const FeatureData d = featurize(recs, o.window, fx, scale, o.drop_label);
  return fit_model(d, o, scale);
}

double cross_validate(const FeatureData& data, const TrainOptions& opt, const ChannelScale& scale,
                      int k) {
  const Eigen::Index n = data.x.rows();
  if (k < 2 || k > n) {
    throw ConfigError("--kfold must be in [2, " + std::to_string(n) + "], got " +
                      std::to_string(k));
  }
  if (data.segment.size() != n || data.position.size() != n) {
    throw DataError("cross_validate: feature data has no segment bookkeeping (use featurize())");
  }
  // Windows per segment, then the fold of each window: its block within the segment.
  std::vector<int> per_segment(static_cast<std::size_t>(data.segment.maxCoeff()) + 1, 0);
  for (Eigen::Index i = 0; i < n; ++i) ++per_segment[static_cast<std::size_t>(data.segment[i])];
  std::vector<int> fold_of(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const int count = per_segment[static_cast<std::size_t>(data.segment[i])];
    fold_of[static_cast<std::size_t>(i)] = data.position[i] * k / count;
  }
  Eigen::Index correct = 0;
  for (int fold = 0; fold < k; ++fold) {
    std::vector<Eigen::Index> tr, te;
    for (Eigen::Index i = 0; i < n; ++i) {
      (fold_of[static_cast<std::size_t>(i)] == fold ? te : tr).push_back(i);
    }
    if (te.empty() || tr.empty()) continue;
    FeatureData a, b;
    a.x = data.x(tr, Eigen::all);
    a.labels = data.labels(tr);
    b.x = data.x(te, Eigen::all);
    b.labels = data.labels(te);
    const IntentModel m = fit_model(a, opt, scale);
    const Eigen::VectorXi pred = m.predict_labels(b.x);
    correct += (pred.array() == b.labels.array()).count();
  }
  return static_cast<double>(correct) / static_cast<double>(n);
}

}  // namespace digitus::intent
