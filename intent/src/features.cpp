#include "digitus/intent/features.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Dense>

#include "digitus/common/error.hpp"

namespace digitus::intent {
namespace {

struct FeatureInfo {
  Feature f;
  const char* name;
  int width;
};
constexpr FeatureInfo kFeatures[] = {
    {Feature::kMav, "mav", 1},   {Feature::kWl, "wl", 1},         {Feature::kZc, "zc", 1},
    {Feature::kSsc, "ssc", 1},   {Feature::kRms, "rms", 1},       {Feature::kVar, "var", 1},
    {Feature::kWamp, "wamp", 1}, {Feature::kIav, "iav", 1},       {Feature::kLd, "ld", 1},
    {Feature::kAr4, "ar4", 4},   {Feature::kHjorth, "hjorth", 3},
};

const FeatureInfo& info(Feature f) {
  for (const auto& i : kFeatures) {
    if (i.f == f) return i;
  }
  return kFeatures[0];
}

std::string allowed_names() {
  std::string s = "htd, tdar, all, or a comma list of";
  for (const auto& i : kFeatures) s += std::string(" ") + i.name;
  return s;
}

double check_threshold(double v, const char* field) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    throw ConfigError(std::string("features.") + field + " must be a finite number >= 0, got " +
                      std::to_string(v));
  }
  return v;
}

}  // namespace

void FeatureParams::validate() const {
  check_threshold(zc_threshold, "zc_threshold");
  check_threshold(ssc_threshold, "ssc_threshold");
  check_threshold(wamp_threshold, "wamp_threshold");
  check_threshold(ld_epsilon, "ld_epsilon");
}

nlohmann::json to_json(const FeatureParams& p) {
  return {{"zc_threshold", p.zc_threshold},
          {"ssc_threshold", p.ssc_threshold},
          {"wamp_threshold", p.wamp_threshold},
          {"ld_epsilon", p.ld_epsilon}};
}

FeatureParams feature_params_from_json(const nlohmann::json& j, const std::string& where) {
  FeatureParams p;
  auto get = [&](const char* key, double& dst) {
    if (!j.contains(key)) return;
    if (!j.at(key).is_number()) {
      throw ModelError(where + ": features.params." + key + " must be a number");
    }
    dst = j.at(key).get<double>();
  };
  get("zc_threshold", p.zc_threshold);
  get("ssc_threshold", p.ssc_threshold);
  get("wamp_threshold", p.wamp_threshold);
  get("ld_epsilon", p.ld_epsilon);
  try {
    p.validate();
  } catch (const ConfigError& e) {
    throw ModelError(where + ": " + e.what());
  }
  return p;
}

const char* feature_name(Feature f) { return info(f).name; }
int feature_width(Feature f) { return info(f).width; }

std::vector<Feature> parse_feature_set(const std::string& spec) {
  if (spec == "htd") return {Feature::kMav, Feature::kZc, Feature::kSsc, Feature::kWl};
  if (spec == "tdar") {
    return {Feature::kMav, Feature::kZc, Feature::kSsc, Feature::kWl, Feature::kAr4};
  }
  if (spec == "all") {
    std::vector<Feature> all;
    for (const auto& i : kFeatures) all.push_back(i.f);
    return all;
  }
  std::vector<Feature> out;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    bool found = false;
    for (const auto& i : kFeatures) {
      if (item == i.name) {
        out.push_back(i.f);
        found = true;
      }
    }
    if (!found) {
      throw ConfigError("unknown feature \"" + item + "\" in feature set \"" + spec +
                        "\"; allowed: " + allowed_names());
    }
  }
  if (out.empty()) throw ConfigError("empty feature set; allowed: " + allowed_names());
  return out;
}

double mav(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  return x.size() ? x.cwiseAbs().sum() / static_cast<double>(x.size()) : 0.0;
}

double wl(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  double s = 0.0;
  for (Eigen::Index i = 1; i < x.size(); ++i) s += std::abs(x[i] - x[i - 1]);
  return s;
}

double zc(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept {
  int n = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    if (x[i] * x[i + 1] < 0.0 && std::abs(x[i] - x[i + 1]) >= thr) ++n;
  }
  return n;
}

double ssc(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept {
  int n = 0;
  for (Eigen::Index i = 1; i + 1 < x.size(); ++i) {
    const double p = (x[i] - x[i - 1]) * (x[i] - x[i + 1]);
    if (p > 0.0 && p >= thr) ++n;
  }
  return n;
}

double rms(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  return x.size() ? std::sqrt(x.squaredNorm() / static_cast<double>(x.size())) : 0.0;
}

double var(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept {
  if (x.size() < 2) return 0.0;
  const double m = x.mean();
  return (x.array() - m).square().sum() / static_cast<double>(x.size() - 1);
}

double wamp(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept {
  int n = 0;
  for (Eigen::Index i = 0; i + 1 < x.size(); ++i) {
    if (std::abs(x[i] - x[i + 1]) >= thr) ++n;
  }
  return n;
}

double iav(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept { return x.cwiseAbs().sum(); }

double log_detector(const Eigen::Ref<const Eigen::VectorXd>& x, double eps) noexcept {
  if (x.size() == 0) return 0.0;
  double s = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) s += std::log(std::abs(x[i]) + eps);
  const double v = std::exp(s / static_cast<double>(x.size()));
  return std::isfinite(v) ? v : 0.0;
}

void ar4(const Eigen::Ref<const Eigen::VectorXd>& x, double out[4]) noexcept {
  // Normal equations R a = r of the least-squares fit x_n ~ sum_k a_k x_{n-k}, n = 4..N-1.
  Eigen::Matrix4d r = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (Eigen::Index n = 4; n < x.size(); ++n) {
    const Eigen::Vector4d phi(x[n - 1], x[n - 2], x[n - 3], x[n - 4]);
    r.noalias() += phi * phi.transpose();
    rhs.noalias() += phi * x[n];
  }
  Eigen::Vector4d a = Eigen::Vector4d::Zero();
  const double scale = r.trace();
  if (scale > 0.0 && std::isfinite(scale)) {
    const Eigen::LDLT<Eigen::Matrix4d> ldlt(r);
    // Reject a (near) singular fit: the smallest pivot relative to the trace.
    if (ldlt.info() == Eigen::Success && ldlt.vectorD().minCoeff() > 1e-12 * scale) {
      a = ldlt.solve(rhs);
    }
  }
  for (int k = 0; k < 4; ++k) out[k] = std::isfinite(a[k]) ? a[k] : 0.0;
}

void hjorth(const Eigen::Ref<const Eigen::VectorXd>& x, double out[3]) noexcept {
  out[0] = out[1] = out[2] = 0.0;
  const Eigen::Index n = x.size();
  if (n < 3) return;
  auto var_n = [](double s, double s2, double m) { return s2 / m - (s / m) * (s / m); };
  double s0 = 0, q0 = 0, s1 = 0, q1 = 0, s2 = 0, q2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    s0 += x[i];
    q0 += x[i] * x[i];
    if (i >= 1) {
      const double d = x[i] - x[i - 1];
      s1 += d;
      q1 += d * d;
    }
    if (i >= 2) {
      const double dd = x[i] - 2.0 * x[i - 1] + x[i - 2];
      s2 += dd;
      q2 += dd * dd;
    }
  }
  const double v0 = var_n(s0, q0, static_cast<double>(n));
  const double v1 = var_n(s1, q1, static_cast<double>(n - 1));
  const double v2 = var_n(s2, q2, static_cast<double>(n - 2));
  out[0] = v0;
  if (v0 <= 0.0 || v1 <= 0.0) return;
  const double mob0 = std::sqrt(v1 / v0);
  out[1] = mob0;
  out[2] = std::sqrt(std::max(v2, 0.0) / v1) / mob0;
}

FeatureExtractor::FeatureExtractor(std::vector<Feature> features, int channels,
                                   FeatureParams params)
    : features_(std::move(features)), channels_(channels), params_(params), size_(0) {
  if (channels_ < 1) throw ConfigError("feature extractor: channels must be >= 1");
  if (features_.empty()) throw ConfigError("feature extractor: empty feature set");
  params_.validate();
  for (Feature f : features_) size_ += feature_width(f) * channels_;
}

void FeatureExtractor::extract(const Window& w, Eigen::Ref<Eigen::VectorXd> out) const noexcept {
  int pos = 0;
  double tmp[4];
  for (Feature f : features_) {
    const int width = feature_width(f);
    for (int c = 0; c < channels_; ++c) {
      const auto x = w.col(c);
      double v = 0.0;
      switch (f) {
        case Feature::kMav:
          v = mav(x);
          break;
        case Feature::kWl:
          v = wl(x);
          break;
        case Feature::kZc:
          v = zc(x, params_.zc_threshold);
          break;
        case Feature::kSsc:
          v = ssc(x, params_.ssc_threshold);
          break;
        case Feature::kRms:
          v = rms(x);
          break;
        case Feature::kVar:
          v = var(x);
          break;
        case Feature::kWamp:
          v = wamp(x, params_.wamp_threshold);
          break;
        case Feature::kIav:
          v = iav(x);
          break;
        case Feature::kLd:
          v = log_detector(x, params_.ld_epsilon);
          break;
        case Feature::kAr4:
          ar4(x, tmp);
          for (int k = 0; k < 4; ++k) out[pos + k * channels_ + c] = tmp[k];
          continue;
        case Feature::kHjorth:
          hjorth(x, tmp);
          for (int k = 0; k < 3; ++k) out[pos + k * channels_ + c] = tmp[k];
          continue;
      }
      out[pos + c] = v;
    }
    pos += width * channels_;
  }
}

std::vector<std::string> FeatureExtractor::names() const {
  std::vector<std::string> out;
  for (Feature f : features_) {
    const int width = feature_width(f);
    for (int k = 0; k < width; ++k) {
      for (int c = 0; c < channels_; ++c) {
        std::string n = feature_name(f);
        if (width > 1) n += "." + std::to_string(k + 1);
        out.push_back(n + "[" + std::to_string(c) + "]");
      }
    }
  }
  return out;
}

}  // namespace digitus::intent
