#include "digitus/bus/participant.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "backends.hpp"
#include "digitus/common/error.hpp"

namespace digitus::bus {

Vendor parse_vendor(std::string_view name) {
  if (name == "fastdds") return Vendor::kFastDds;
  if (name == "cyclonedds") return Vendor::kCycloneDds;
  if (name == "fake") return Vendor::kFake;
  throw ConfigError("unknown DDS vendor '" + std::string(name) +
                    "'; allowed: fastdds, cyclonedds, fake");
}

const char* to_string(Vendor v) {
  switch (v) {
    case Vendor::kFastDds:
      return "fastdds";
    case Vendor::kCycloneDds:
      return "cyclonedds";
    case Vendor::kFake:
      return "fake";
  }
  return "?";
}

bool vendor_available(Vendor v) {
  switch (v) {
    case Vendor::kFake:
      return true;
#ifdef DIGITUS_BUS_HAS_FASTDDS
    case Vendor::kFastDds:
      return true;
#endif
#ifdef DIGITUS_BUS_HAS_CYCLONEDDS
    case Vendor::kCycloneDds:
      return true;
#endif
    default:
      return false;
  }
}

Vendor default_vendor() {
#if defined(DIGITUS_BUS_HAS_CYCLONEDDS)
  return Vendor::kCycloneDds;
#elif defined(DIGITUS_BUS_HAS_FASTDDS)
  return Vendor::kFastDds;
#else
  return Vendor::kFake;
#endif
}

void ParticipantConfig::apply_environment() {
  if (const char* v = std::getenv("DIGITUS_DDS"); v && *v) vendor = parse_vendor(v);
  if (const char* d = std::getenv("DIGITUS_DDS_DOMAIN"); d && *d) {
    char* end = nullptr;
    const long id = std::strtol(d, &end, 10);
    if (*end != '\0')
      throw ConfigError("DIGITUS_DDS_DOMAIN='" + std::string(d) +
                        "' is not an integer; allowed: 0..232");
    domain_id = static_cast<int>(id);
  }
  if (const char* p = std::getenv("DIGITUS_DDS_PROFILE"); p && *p) profile = p;
  if (const char* s = std::getenv("DIGITUS_DDS_SECURITY"); s && *s) security = s;
}

SecurityFiles security_files(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path base = std::filesystem::absolute(dir, ec);
  if (ec || !std::filesystem::is_directory(base))
    throw FileError("DDS Security directory '" + dir +
                    "' does not exist (make it with digitus-pki, docs/security.md)");
  auto file = [&](const char* name) {
    const std::filesystem::path f = base / name;
    if (!std::filesystem::is_regular_file(f))
      throw FileError("DDS Security: '" + f.string() +
                      "' is missing (a node directory of digitus-pki holds identity_ca.pem, "
                      "cert.pem, key.pem, permissions_ca.pem, governance.p7s, permissions.p7s)");
    return f.string();
  };
  SecurityFiles s{file("identity_ca.pem"),    file("cert.pem"),       file("key.pem"),
                  file("permissions_ca.pem"), file("governance.p7s"), file("permissions.p7s"),
                  ""};
  if (std::filesystem::is_regular_file(base / "identity_crl.pem"))
    s.identity_crl = (base / "identity_crl.pem").string();
  return s;
}

std::string ParticipantConfig::resolved_profile() const {
  std::string out = profile;
  const std::string key = "{vendor}";
  for (auto pos = out.find(key); pos != std::string::npos; pos = out.find(key))
    out.replace(pos, key.size(), to_string(vendor));
  return out;
}

void ParticipantConfig::validate() const {
  if (domain_id < 0 || domain_id > kMaxDomainId)
    throw ConfigError("DDS domain id " + std::to_string(domain_id) +
                      " is out of range; allowed: 0..232");
  if (!vendor_available(vendor))
    throw ConfigError(std::string("DDS vendor '") + to_string(vendor) +
                      "' is not built into this binary (CMake option DIGITUS_WITH_" +
                      (vendor == Vendor::kFastDds ? "FASTDDS" : "CYCLONEDDS") + "=OFF)");
  if (max_local_participants < 1 || max_local_participants > 120)
    throw ConfigError("max_local_participants " + std::to_string(max_local_participants) +
                      " is out of range; allowed: 1..120");
  if (!(sample_time_s > 0.0 && sample_time_s <= 1.0))
    throw ConfigError("participant sample time " + std::to_string(sample_time_s) +
                      " s is out of range; allowed: (0, 1] s");
  if (!security.empty()) {
    if (vendor == Vendor::kFake)
      throw ConfigError("DDS Security is not available with the fake backend; allowed: "
                        "--security with fastdds or cyclonedds");
    // Cyclone 0.10's access control parser takes domain ids 0..230 only.
    if (domain_id > kMaxSecureDomainId)
      throw ConfigError("DDS domain id " + std::to_string(domain_id) +
                        " cannot be secured; allowed with --security: 0..230");
    (void)security_files(security);
  }
  const std::string path = resolved_profile();
  if (!path.empty() && vendor != Vendor::kFake) {
    std::ifstream f(path);
    if (!f)
      throw FileError("DDS profile file '" + path + "' cannot be opened (vendor " +
                      to_string(vendor) + ")");
  }
}

const char* to_string(WriteStatus s) {
  switch (s) {
    case WriteStatus::kOk:
      return "ok";
    case WriteStatus::kTooLong:
      return "too_long";
    case WriteStatus::kTimeout:
      return "timeout";
    case WriteStatus::kError:
      return "error";
  }
  return "?";
}

Participant::Participant(ParticipantConfig config) : config_(std::move(config)) {
  config_.validate();
  switch (config_.vendor) {
    case Vendor::kFake:
      impl_ = detail::make_fake_backend(config_);
      break;
#ifdef DIGITUS_BUS_HAS_FASTDDS
    case Vendor::kFastDds:
      impl_ = detail::make_fastdds_backend(config_);
      break;
#endif
#ifdef DIGITUS_BUS_HAS_CYCLONEDDS
    case Vendor::kCycloneDds:
      impl_ = detail::make_cyclonedds_backend(config_);
      break;
#endif
    default:
      break;
  }
  if (!impl_)
    throw ConfigError(std::string("DDS vendor '") + to_string(config_.vendor) +
                      "' is not available");
}

Participant::~Participant() = default;

}  // namespace digitus::bus
