#include "digitus/controller/carima.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::controller {
namespace {

constexpr const char* kFormat = "digitus.carima";
constexpr int kVersion = 1;

void check_finite(const Poly& p, const char* name) {
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i])) {
      throw ModelError(std::string("model field ") + name + "[" + std::to_string(i) +
                       "] is not finite");
    }
  }
}

void check_monic(const Poly& p, const char* name) {
  if (p.size() == 0) throw ModelError(std::string("model field ") + name + " is empty");
  if (std::abs(p[0] - 1.0) > 1e-12) {
    throw ModelError(std::string("model field ") + name + "[0] must be 1 (monic), got " +
                     std::to_string(p[0]));
  }
}

Poly poly_from_json(const nlohmann::json& j, const char* key, const std::string& where,
                    bool required) {
  if (!j.contains(key)) {
    if (required) throw ModelError(where + ": missing field \"" + key + "\"");
    return Poly::Ones(1);
  }
  const auto& v = j.at(key);
  if (!v.is_array() || v.empty() || v.size() > static_cast<std::size_t>(kMaxPolyLength)) {
    throw ModelError(where + ": field \"" + key + "\" must be an array of 1.." +
                     std::to_string(kMaxPolyLength) + " numbers");
  }
  Poly p(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) {
      throw ModelError(where + ": " + key + "[" + std::to_string(i) + "] is not a number");
    }
    p[static_cast<Eigen::Index>(i)] = v[i].get<double>();
  }
  return p;
}

std::vector<double> to_vec(const Poly& p) { return {p.data(), p.data() + p.size()}; }

}  // namespace

Poly CarimaModel::position_a() const { return integrating ? conv(a, delta()) : a; }

double CarimaModel::dc_gain() const {
  const double a1 = a.sum();
  if (a1 == 0.0) return std::numeric_limits<double>::infinity();
  return b.sum() / a1;
}

void CarimaModel::validate(bool require_stable) const {
  check_monic(a, "A");
  check_monic(c, "C");
  check_finite(a, "A");
  check_finite(b, "B");
  check_finite(c, "C");
  if (b.size() == 0 || b.cwiseAbs().maxCoeff() == 0.0) {
    throw ModelError("model field B must have a non-zero coefficient");
  }
  if (nk < 1 || nk > kMaxDelay) {
    throw ModelError("model field nk must be 1.." + std::to_string(kMaxDelay) +
                     " (samples before b0 acts), got " + std::to_string(nk));
  }
  for (const auto* p : {&a, &b, &c}) {
    if (p->size() > kMaxPolyLength)
      throw ModelError("model polynomials have at most " + std::to_string(kMaxPolyLength) +
                       " coefficients, got " + std::to_string(p->size()));
  }
  if (!(ts >= 1e-5 && ts <= 10.0)) {
    throw ModelError("model field ts must be 1e-5..10 s, got " +
                     std::to_string(ts));
  }
  if (!is_stable(c)) throw ModelError("model field C must have all roots inside |z| = 1");
  if (require_stable && !is_stable(a)) {
    std::ostringstream os;
    os << "model field A has a pole on or outside the unit circle (poles:";
    for (const auto& z : roots(a)) os << " " << z.real() << (z.imag() >= 0 ? "+" : "") << z.imag()
                                      << "j";
    os << "); a stable A is required here"
       << (integrating ? "" : " (for a type-1 plant identify on increments, integrating: true)");
    throw ModelError(os.str());
  }
}

CarimaModel zoh_integrator_lag(double gain, double tau, double ts) {
  if (!(tau > 0) || !(ts > 0) || !std::isfinite(gain)) {
    throw ModelError("zoh_integrator_lag: need finite gain, tau > 0 and ts > 0");
  }
  const double p = std::exp(-ts / tau);
  CarimaModel m;
  m.a = (Poly(2) << 1.0, -p).finished();
  m.b = (Poly(2) << gain * (ts - tau * (1 - p)), gain * (tau * (1 - p) - p * ts)).finished();
  m.nk = 1;
  m.ts = ts;
  m.integrating = true;
  m.source = {{"method", "zoh_integrator_lag"}, {"gain", gain}, {"tau", tau}};
  return m;
}

nlohmann::json to_json(const CarimaModel& m) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["ts"] = m.ts;
  j["nk"] = m.nk;
  j["integrating"] = m.integrating;
  j["A"] = to_vec(m.a);
  j["B"] = to_vec(m.b);
  j["C"] = to_vec(m.c);
  j["input_unit"] = m.input_unit;
  j["output_unit"] = m.output_unit;
  j["source"] = m.source;
  return j;
}

CarimaModel carima_from_json(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw ModelError(where + ": a model file holds a JSON object");
  static const char* const kKeys[] = {"format", "version", "ts",         "nk",
                                      "integrating", "A", "B", "C", "input_unit",
                                      "output_unit", "source"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (std::find_if(std::begin(kKeys), std::end(kKeys),
                     [&](const char* k) { return it.key() == k; }) == std::end(kKeys)) {
      std::string allowed;
      for (const char* k : kKeys) allowed += std::string(allowed.empty() ? "" : ", ") + k;
      throw ModelError(where + ": unknown field \"" + it.key() + "\"; allowed: " + allowed);
    }
  }
  if (j.value("format", std::string()) != kFormat) {
    throw ModelError(where + ": field \"format\" must be \"" + kFormat + "\"");
  }
  if (!j.contains("version") || !j.at("version").is_number_integer() ||
      j.at("version").get<int>() != kVersion) {
    throw ModelError(where + ": field \"version\" must be " + std::to_string(kVersion));
  }
  CarimaModel m;
  m.a = poly_from_json(j, "A", where, true);
  m.b = poly_from_json(j, "B", where, true);
  m.c = poly_from_json(j, "C", where, false);
  if (!j.contains("ts") || !j.at("ts").is_number()) {
    throw ModelError(where + ": field \"ts\" (sample time, s) must be a number");
  }
  m.ts = j.at("ts").get<double>();
  if (!j.contains("nk") || !j.at("nk").is_number_integer()) {
    throw ModelError(where + ": field \"nk\" (delay in samples) must be an integer");
  }
  const auto nk = j.at("nk").get<std::int64_t>();
  if (nk < 1 || nk > kMaxDelay) {
    throw ModelError(where + ": field \"nk\" (delay in samples) must be 1.." +
                     std::to_string(kMaxDelay) + ", got " + std::to_string(nk));
  }
  m.nk = static_cast<int>(nk);
  if (j.contains("integrating")) {
    if (!j.at("integrating").is_boolean()) {
      throw ModelError(where + ": field \"integrating\" must be true or false");
    }
    m.integrating = j.at("integrating").get<bool>();
  }
  for (const char* k : {"input_unit", "output_unit"}) {
    if (j.contains(k) && !j.at(k).is_string())
      throw ModelError(where + ": field \"" + k + "\" must be a string");
  }
  m.input_unit = j.value("input_unit", m.input_unit);
  m.output_unit = j.value("output_unit", m.output_unit);
  if (j.contains("source")) m.source = j.at("source");
  try {
    m.validate(false);
  } catch (const ModelError& e) {
    throw ModelError(where + ": " + e.what());
  }
  return m;
}

CarimaModel load_model(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw FileError("cannot open model file " + path);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw FileError("model file " + path + " is not valid JSON: " + e.what());
  }
  return carima_from_json(j, path);
}

void save_model(const CarimaModel& m, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw FileError("cannot write model file " + path);
  out << to_json(m).dump(2) << "\n";
  if (!out) throw FileError("error while writing model file " + path);
}

}  // namespace digitus::controller
