#include "digitus/finger/model_reload.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <sstream>

#include "digitus/common/error.hpp"
#include "digitus/controller/poly.hpp"

namespace digitus::finger {

namespace {
template <std::size_t N>
void copy_text(std::array<char, N>& dst, const std::string& s) {
  const std::size_t n = std::min(s.size(), N - 1);
  std::memcpy(dst.data(), s.data(), n);
  dst[n] = '\0';
}
double number_or_nan(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) && j.at(key).is_number() ? j.at(key).get<double>()
                                                                   : std::nan("");
}
}  // namespace

ModelInfo describe_model(const controller::CarimaModel& m, std::uint64_t hash) {
  ModelInfo i;
  i.hash = hash;
  const nlohmann::json& s = m.source;
  if (s.is_object() && s.contains("method") && s.at("method").is_string())
    copy_text(i.method, s.at("method").get<std::string>());
  i.fit_val = number_or_nan(s, "fit_val");
  i.fit_val_position = number_or_nan(s, "fit_val_position");
  if (s.is_object() && s.contains("commissioned") && s.at("commissioned").is_object() &&
      s.at("commissioned").contains("date") && s.at("commissioned").at("date").is_string())
    copy_text(i.date, s.at("commissioned").at("date").get<std::string>());
  return i;
}

std::string model_refusal(const controller::CarimaModel& m, double ts) {
  if (std::fabs(m.ts - ts) > 1e-9 * ts) {
    std::ostringstream o;
    o << "sample time " << m.ts << " s, the node runs at " << ts << " s";
    return o.str();
  }
  // Stability beyond the integrator: the roots of A of the identified signal must lie inside
  // the unit circle for an integrating model (its integrator is the Delta the GPC adds); a
  // position model may carry the finger's one integrator as a root at z = 1.
  int at_one = 0;
  for (const auto& p : controller::roots(m.a)) {
    if (std::abs(p) < 1.0 - 1e-9) continue;
    if (!m.integrating && std::abs(p - 1.0) < 1e-6 && at_one == 0) {
      ++at_one;
      continue;
    }
    std::ostringstream o;
    o << "unstable beyond the integrator: pole " << p.real() << (p.imag() < 0 ? "" : "+")
      << p.imag() << "i, |z| = " << std::abs(p) << " >= 1";
    return o.str();
  }
  return "";
}

bool addressed_to(const bus::ModelCommand& c, std::string_view node_name,
                  std::uint32_t controller_id) noexcept {
  if (!c.node.view().empty()) return c.node.view() == node_name;
  return c.controller_id != 0 && c.controller_id == controller_id;
}

std::string model_request_refusal(const bus::ModelCommand& c, std::uint32_t controller_id) {
  if (c.controller_id != 0 && c.controller_id != controller_id)
    return "controller_id " + std::to_string(c.controller_id) + " is not this node's (" +
           std::to_string(controller_id) + ")";
  const std::string path(c.model_path.view());
  if (path.empty()) return "no model_path in the request";
  if (path.front() != '/')
    return "model_path '" + path +
           "' is not absolute (the node's working directory is not the "
           "sender's)";
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    return "model_path '" + path + "' does not exist: " + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "model_path '" + path + "' is not a regular file";
  return "";
}

LoadedModel load_checked_model(const std::string& path, double ts) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError("cannot read the model file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::exception& e) {
    throw ModelError(path + ": not JSON: " + e.what());
  }
  LoadedModel out{controller::carima_from_json(j, path), {}};
  if (const std::string why = model_refusal(out.model, ts); !why.empty())
    throw ModelError(path + ": " + why);
  out.info = describe_model(out.model, fnv1a64(bytes));
  if (out.info.date[0] == '\0') {  // no commissioning date: the file's time
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      std::tm tm{};
      gmtime_r(&st.st_mtime, &tm);
      char buf[32];
      std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
      copy_text(out.info.date, buf);
    }
  }
  return out;
}

}  // namespace digitus::finger
