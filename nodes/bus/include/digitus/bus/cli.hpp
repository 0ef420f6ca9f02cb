#pragma once
// The bus's command-line options, the same in every node and tool:
//   --dds fastdds|cyclonedds|fake   --domain 0..232   --dds-profile FILE ("{vendor}" expands)
//   --security DIR (DDS Security credentials, docs/security.md)
// Environment (DIGITUS_DDS, DIGITUS_DDS_DOMAIN, DIGITUS_DDS_PROFILE, DIGITUS_DDS_SECURITY) applies first; flags win.
#include <climits>
#include <string>

#include <CLI/CLI.hpp>

#include "digitus/bus/participant.hpp"

namespace digitus::bus {

/// Options bound to add_bus_options(); call finish() after app.parse().
struct BusCli {
  std::string vendor;
  static constexpr int kUnset = INT_MIN;
  int domain = kUnset;
  std::string profile;
  std::string security;

  /// Builds the config: defaults, then environment, then flags. Throws ConfigError.
  ParticipantConfig finish(const std::string& node_name) const {
    ParticipantConfig c;
    c.name = node_name;
    c.apply_environment();
    if (!vendor.empty()) c.vendor = parse_vendor(vendor);
    if (domain != kUnset) c.domain_id = domain;
    if (!profile.empty()) c.profile = profile;
    if (!security.empty()) c.security = security;
    c.validate();
    return c;
  }
};

inline void add_bus_options(CLI::App& app, BusCli& cli) {
  app.add_option("--dds", cli.vendor, "DDS vendor: fastdds | cyclonedds | fake (env DIGITUS_DDS)");
  app.add_option("--domain", cli.domain, "DDS domain id 0..232 (env DIGITUS_DDS_DOMAIN)");
  app.add_option("--dds-profile", cli.profile,
                 "vendor profile file; '{vendor}' expands to the vendor name, e.g. "
                 "deploy/dds/{vendor}-multiboard.xml (env DIGITUS_DDS_PROFILE; default: "
                 "built-in loopback-only settings)");
  app.add_option("--security", cli.security,
                 "DDS Security: this node's credential directory made by digitus-pki "
                 "(docs/security.md; env DIGITUS_DDS_SECURITY; default: no security)");
}

}  // namespace digitus::bus
