#pragma once
// Time-domain EMG features, computed per channel on one window.
//   Hudgins et al. 1993 (HTD): MAV, WL, ZC and SSC with thresholds.
//   Phinyomark et al. 2012 ("Feature reduction and selection for EMG signal classification"):
//   RMS, VAR, WAMP, IAV, log detector (LD), autoregressive coefficients (AR4).
//   Hjorth 1970: activity, mobility, complexity.
// Feature sets are selected by name, as in LibEMG: "htd" = MAV, ZC, SSC, WL; "tdar" = HTD + AR4;
// "all" = every feature; or a comma-separated list ("mav,rms,wamp").
// The output vector is feature-major: [f0(ch0..chC-1), f1(ch0..), ...].
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "digitus/intent/window.hpp"

namespace digitus::intent {

/// The single-channel features. Some produce several values per channel (AR4: 4, Hjorth: 3).
enum class Feature { kMav, kWl, kZc, kSsc, kRms, kVar, kWamp, kIav, kLd, kAr4, kHjorth };

/// Thresholds, in the units of the (normalised) signal.
struct FeatureParams {
  double zc_threshold = 0.05;    ///< ZC: sign change with |x_i - x_{i+1}| >= threshold
  double ssc_threshold = 0.005;  ///< SSC: (x_i - x_{i-1})(x_i - x_{i+1}) >= threshold, > 0
  double wamp_threshold = 0.1;   ///< WAMP: |x_i - x_{i+1}| >= threshold
  double ld_epsilon = 1e-6;      ///< LD uses log(|x| + epsilon): a quantised zero stays finite
  /// Throws ConfigError naming the field (thresholds >= 0, epsilon >= 0).
  void validate() const;
};

nlohmann::json to_json(const FeatureParams& p);
FeatureParams feature_params_from_json(const nlohmann::json& j, const std::string& where);

/// Name of a feature ("mav", "wl", ...), and how many values it gives per channel.
const char* feature_name(Feature f);
int feature_width(Feature f);
/// Parses a feature set name or comma list; throws ConfigError listing the allowed names.
std::vector<Feature> parse_feature_set(const std::string& spec);

// Single-channel features on x (one channel of one window). Hand-checkable definitions:
double mav(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;  ///< (1/N) sum |x_i|
double wl(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;   ///< sum |x_i - x_{i-1}|
double zc(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept;   ///< count
double ssc(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept;  ///< count
double rms(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;  ///< sqrt((1/N) sum x_i^2)
/// Sample variance about the window mean, 1/(N-1) sum (x_i - mean)^2 (as LibEMG's VAR).
double var(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;
double wamp(const Eigen::Ref<const Eigen::VectorXd>& x, double thr) noexcept;  ///< count
double iav(const Eigen::Ref<const Eigen::VectorXd>& x) noexcept;               ///< sum |x_i|
/// Log detector exp((1/N) sum log(|x_i| + eps)).
double log_detector(const Eigen::Ref<const Eigen::VectorXd>& x, double eps) noexcept;
/// AR coefficients a_1..a_4 of x_n = sum_k a_k x_{n-k} + e_n by least squares over
/// n = 4..N-1 (covariance method). A singular fit (e.g. a constant window) gives zeros.
void ar4(const Eigen::Ref<const Eigen::VectorXd>& x, double out[4]) noexcept;
/// Hjorth activity var(x), mobility sqrt(var(x')/var(x)), complexity mobility(x')/mobility(x),
/// with x' the first difference and var about the mean with 1/N. Zero-variance -> 0.
void hjorth(const Eigen::Ref<const Eigen::VectorXd>& x, double out[3]) noexcept;

/// Extracts a feature set from a window into a preallocated vector; no allocation, no throw.
class FeatureExtractor {
 public:
  FeatureExtractor(std::vector<Feature> features, int channels, FeatureParams params = {});
  /// Length of the feature vector: channels * sum of feature widths.
  [[nodiscard]] int size() const noexcept { return size_; }
  /// out must have size(); w has one column per channel.
  void extract(const Window& w, Eigen::Ref<Eigen::VectorXd> out) const noexcept;
  /// Names of the features, e.g. "mav[0]", "ar4.2[7]" (for reports and model files).
  [[nodiscard]] std::vector<std::string> names() const;
  [[nodiscard]] const std::vector<Feature>& features() const noexcept { return features_; }
  [[nodiscard]] const FeatureParams& params() const noexcept { return params_; }
  [[nodiscard]] int channels() const noexcept { return channels_; }

 private:
  std::vector<Feature> features_;
  int channels_;
  FeatureParams params_;
  int size_;
};

}  // namespace digitus::intent
