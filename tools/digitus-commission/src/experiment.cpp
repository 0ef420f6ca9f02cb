#include "digitus/commission/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/common/fingers.hpp"
#include "digitus/plant_sim/params.hpp"

namespace digitus::commission {

namespace {
std::vector<std::string> split_list(const std::string& list, const char* what) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty())
      throw ConfigError(std::string(what) + " '" + list + "': empty name in the list");
    out.push_back(item);
  }
  if (out.empty()) throw ConfigError(std::string(what) + ": empty list");
  return out;
}
}  // namespace

void ExperimentOptions::validate() const {
  if (!(ts > 0) || !std::isfinite(ts))
    throw ConfigError("--ts must be > 0 s, got " + std::to_string(ts));
  if (!(amplitude_pct > 0 && amplitude_pct <= 100))
    throw ConfigError("--amplitude must be in (0, 100] % duty, got " +
                      std::to_string(amplitude_pct));
  if (clock_period < 1) throw ConfigError("--clock-period must be >= 1 sample");
  if (samples < 200)
    throw ConfigError("--samples must be >= 200 per posture (identification needs them), got " +
                      std::to_string(samples));
  if (!(guard_low_deg < guard_high_deg)) throw ConfigError("--guard: low must be below high (deg)");
  if (postures.empty()) throw ConfigError("--postures: at least one posture");
  if (postures.size() == 1 && !(split > 0.1 && split < 0.9))
    throw ConfigError("--split must be in (0.1, 0.9) with one posture");
  if (!(lowpass_hz >= 0) || lowpass_hz >= 0.5 / ts)
    throw ConfigError("--lowpass must be in [0, Nyquist) Hz");
  ident::PrbsOptions p;
  p.register_length = register_length;
  p.clock_period = clock_period;
  p.validate();
}

std::vector<double> ExperimentOptions::excitation() const {
  ident::PrbsOptions p;
  p.register_length = register_length;
  p.clock_period = clock_period;
  p.low = -amplitude_pct;
  p.high = amplitude_pct;
  p.seed = seed;
  return ident::prbs(p, samples);
}

std::vector<std::size_t> parse_fingers(const std::string& list) {
  std::vector<std::size_t> out;
  if (list == "all") {
    for (std::size_t i = 0; i < kFingerCount; ++i) out.push_back(i);
    return out;
  }
  for (const auto& name : split_list(list, "--fingers")) {
    std::size_t id = 0;
    try {
      id = finger_id(name);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("--fingers: ") + e.what());
    }
    if (std::find(out.begin(), out.end(), id) != out.end())
      throw ConfigError("--fingers: '" + name + "' given twice");
    out.push_back(id);
  }
  return out;
}

std::vector<std::string> parse_postures(const std::string& list) {
  std::vector<std::string> out = split_list(list, "--postures");
  for (const auto& p : out) {
    try {
      (void)plant_sim::parse_posture(p);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("--postures: ") + e.what());
    }
    if (std::count(out.begin(), out.end(), p) > 1)
      throw ConfigError("--postures: '" + p + "' given twice");
  }
  return out;
}

FingerExperiment::FingerExperiment(const std::vector<double>& excitation,
                                   const ExperimentOptions& opt)
    : excitation_(excitation),
      u_(excitation.size(), 0.0),
      y_(excitation.size(), 0.0),
      missing_(excitation.size(), 0),
      ts_(opt.ts),
      lo_(opt.guard_low_deg),
      hi_(opt.guard_high_deg),
      samples_(static_cast<int>(excitation.size())) {}

double FingerExperiment::on_state(double y) noexcept {
  if (done()) return 0.0;
  const auto i = static_cast<std::size_t>(n_);
  double u = excitation_[i];
  // Guard the end stops as sim::identify_finger does (same rule, same order).
  if ((y > hi_ && u > 0) || (y < lo_ && u < 0)) u = -u;
  if (!std::isfinite(y)) u = 0.0;
  y_[i] = y;
  u_[i] = u;
  // Rows missed just before: interpolate y between the last seen row and this one.
  if (i > 0 && missing_[i - 1]) {
    std::size_t j = i;
    while (j > 0 && missing_[j - 1]) --j;  // j: first missing row; j - 1 the last seen
    const double y0 = j > 0 ? y_[j - 1] : y;
    for (std::size_t m = j; m < i; ++m)
      y_[m] = y0 + (y - y0) * static_cast<double>(m - j + 1) / static_cast<double>(i - j + 1);
  }
  ++n_;
  return u;
}

void FingerExperiment::set_applied(double applied) noexcept {
  if (n_ < 1 || !std::isfinite(applied)) return;
  u_[static_cast<std::size_t>(n_ - 1)] = applied;
}

void FingerExperiment::on_missed_tick() noexcept {
  if (done()) return;
  const auto i = static_cast<std::size_t>(n_);
  u_[i] = i > 0 ? u_[i - 1] : 0.0;  // the plant held the previous duty (or none)
  y_[i] = i > 0 ? y_[i - 1] : 0.0;  // replaced when the next state arrives
  missing_[i] = 1;
  ++gaps_;
  ++n_;
}

ident::Dataset FingerExperiment::dataset(const std::string& name) const {
  ident::Dataset d;
  const auto n = static_cast<Eigen::Index>(n_);
  d.u = Eigen::Map<const Eigen::VectorXd>(u_.data(), n);
  d.y = Eigen::Map<const Eigen::VectorXd>(y_.data(), n);
  d.ts = ts_;
  d.name = name;
  return d;
}

ident::Report identify_logs(const std::map<std::string, ident::Dataset>& logs,
                            const ExperimentOptions& opt, ident::Options io) {
  io.integrating = true;
  if (io.lowpass_hz == 0.0) io.lowpass_hz = opt.lowpass_hz;
  const auto get = [&](const std::string& p) -> const ident::Dataset& {
    const auto it = logs.find(p);
    if (it == logs.end()) throw DataError("no log recorded in posture '" + p + "'");
    return it->second;
  };
  if (opt.postures.size() >= 2)
    return ident::identify_all(get(opt.postures[0]), get(opt.postures[1]), io);
  const auto [id, val] = ident::split(get(opt.postures[0]), opt.split);
  return ident::identify_all(id, val, io);
}

nlohmann::json finger_report(const ident::Report& r, const std::string& model_file) {
  const nlohmann::json full = ident::to_json(r);
  nlohmann::json models = nlohmann::json::array();
  for (const auto& m : full.at("models")) {
    nlohmann::json row;
    for (const char* k : {"method", "fit_id", "fit_val", "fit_val_position", "poles", "dc_gain"})
      if (m.contains(k)) row[k] = m.at(k);
    models.push_back(row);
  }
  return {{"models", models},
          {"selected", r.models.at(r.selected).method},
          {"model_file", model_file},
          {"identification", r.id_name},
          {"validation", r.val_name}};
}

}  // namespace digitus::commission
