#include "digitus/launch/board_emit.hpp"

#include <arpa/inet.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "digitus/bus/participant.hpp"
#include "digitus/common/error.hpp"

extern char** environ;

namespace digitus::launch {

namespace {

namespace fs = std::filesystem;

bool is_ipv4(const std::string& a) {
  in_addr out{};
  return inet_pton(AF_INET, a.c_str(), &out) == 1;
}

// systemd's EnvironmentFile and the unit's `sh -c 'exec "$DIGITUS_EXEC" $DIGITUS_ARGS'` split
// DIGITUS_ARGS on whitespace and would expand globs; the env files are also sourced by sh in
// the tests. So an argument carries none of these, and a value none of the quoting ones.
constexpr const char* kArgForbidden = " \t\n\r\"'\\$`*?[]";
constexpr const char* kValueForbidden = "\n\r\"\\$`";

void check_chars(const std::string& s, const char* forbidden, const std::string& where) {
  const auto bad = s.find_first_of(forbidden);
  if (bad == std::string::npos) return;
  const char ch = s[bad];
  const std::string shown = ch == ' ' ? "a space" : ch == '\t' ? "a tab" : ch == '\n' ? "a newline"
                            : ch == '\r' ? "a carriage return" : std::string("'") + ch + "'";
  throw ConfigError(where + ": '" + s + "' contains " + shown +
                    ", which a systemd env file and the unit's shell cannot carry (not allowed: "
                    "whitespace, quotes, backslash, '$', '`', '*', '?', '[', ']')");
}

std::string vendor_of(const Manifest& m, const NodeSpec& n) {
  if (!n.dds.empty()) return n.dds;
  if (!n.board.empty()) {
    const auto it = m.boards.find(n.board);
    if (it != m.boards.end() && !it->second.dds.empty()) return it->second.dds;
  }
  return m.dds;
}

std::string executable_path(const NodeSpec& n, const BoardPaths& p) {
  if (n.executable.find('/') != std::string::npos) return n.executable;
  return (fs::path(p.bin_dir) / n.executable).string();
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from == to) return s;
  for (std::size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size())) {
    s.replace(i, from.size(), to);
  }
  return s;
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

// The node's command line on the board: the manifest's args, and for a bus node its config
// (which carries the real-time setting; the vendor, domain and profile come from board.env).
std::vector<std::string> board_args(const NodeSpec& n, const BoardPaths& p) {
  std::vector<std::string> a = n.args;
  if (n.bus_args) a.insert(a.end(), {"--config", (fs::path(p.etc_dir) / (n.name + ".yaml")).string()});
  return a;
}

// Where a node's DDS Security credentials live on the board (the digitus-pki layout).
std::string security_dir(const BoardPaths& p, const std::string& node) {
  return (fs::path(p.etc_dir) / "security" / node).string();
}

// The node's credentials from the manifest's digitus-pki directory, as emitted files; the
// private key is marked secret (0600). A missing file names the node and the tool to run.
void add_credentials(const Manifest& m, const std::string& node, bool required,
                     std::vector<EmittedFile>& out) {
  static const char* const kFiles[] = {"identity_ca.pem",    "cert.pem",       "key.pem",
                                       "permissions_ca.pem", "governance.p7s", "permissions.p7s",
                                       "identity_crl.pem"};
  const fs::path dir = fs::path(m.security.dir) / node;
  if (!fs::is_directory(dir)) {
    if (!required) return;
    throw FileError(m.path + ": security is on, but node '" + node + "' has no credentials in '" +
                    dir.string() + "' (make them with digitus-pki, docs/security.md)");
  }
  for (const char* f : kFiles) {
    const fs::path src = dir / f;
    if (!fs::is_regular_file(src)) {
      if (std::string(f) == "identity_crl.pem") continue;  // optional: no revocation list
      throw FileError(m.path + ": node '" + node + "': '" + src.string() +
                      "' is missing (make it with digitus-pki, docs/security.md)");
    }
    std::ifstream in(src, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (!in) throw FileError("cannot read '" + src.string() + "'");
    out.push_back({"etc/security/" + node + "/" + f, text.str(), std::string(f) == "key.pem"});
  }
}

std::string unit_of(const std::string& node) { return "digitus@" + node + ".service"; }

// A dependency on another board cannot be waited for on this one. What the manifest meant by
// it is also an order on this board: the node started after every node the manifest starts
// before it (the plant, the clock, last: docs/realtime.md). So it waits for those instead.
std::vector<std::string> after_on_board(const NodeSpec& n, const std::vector<const NodeSpec*>& nodes,
                                        const std::set<std::string>& on_board) {
  bool cross = false;
  for (const auto& d : n.depends_on) cross = cross || !on_board.count(d);
  std::vector<std::string> out;
  if (!cross) return out;
  for (const NodeSpec* e : nodes) {
    if (e->name == n.name) break;
    bool dep = false;
    for (const auto& d : n.depends_on) dep = dep || d == e->name;
    if (!dep) out.push_back(e->name);
  }
  return out;
}

std::string node_config(const Manifest& m, const NodeSpec& n, const std::string& board) {
  std::ostringstream o;
  o << "# " << n.executable << " on board '" << board << "' (digitus-launch " << m.path
    << " --board " << board << " --emit): docs/deploy.md\n"
    << "# realtime: the node applies it before its DDS participant exists (docs/realtime.md)\n"
    << "realtime: " << n.realtime.to_yaml() << '\n';
  return o.str();
}

std::string node_env(const Manifest& m, const NodeSpec& n, const BoardPaths& p,
                     const std::string& board) {
  const std::string where = m.path + ": board '" + board + "', node '" + n.name + "'";
  std::ostringstream o;
  o << "# " << p.etc_dir << "/" << n.name << ".env: node '" << n.name << "' of board '" << board
    << "' (emitted from " << m.path << ")\n";
  const std::string exe = executable_path(n, p);
  check_chars(exe, kArgForbidden, where + ", executable");
  o << "DIGITUS_EXEC=" << exe << '\n';
  const auto args = board_args(n, p);
  for (const auto& a : args) check_chars(a, kArgForbidden, where + ", args");
  std::vector<std::string> unit_args = args;
  // DDS Security: the unit passes the node's credentials itself (board.yaml's launcher does
  // it from its security: block instead).
  if (m.security.enabled && n.bus_args)
    unit_args.insert(unit_args.end(), {"--security", security_dir(p, n.name)});
  o << "DIGITUS_ARGS=\"" << join(unit_args, " ") << "\"\n";
  // A node whose vendor differs from the board's (its own dds: in the manifest).
  if (!n.dds.empty()) o << "DIGITUS_DDS=" << n.dds << '\n';
  for (const auto& [k, v] : n.env) {
    check_chars(v, kValueForbidden, where + ", env " + k);
    o << k << "=\"" << v << "\"\n";
  }
  return o.str();
}

std::string node_dropin(const Manifest& m, const NodeSpec& n, const BoardPaths& p,
                        const std::string& board, const std::vector<const NodeSpec*>& nodes,
                        const std::set<std::string>& on_board, std::vector<std::string>& notes) {
  std::ostringstream u, s;
  for (const auto& e : after_on_board(n, nodes, on_board))
    u << "After=" << unit_of(e) << "\nWants=" << unit_of(e) << '\n';
  for (const auto& d : n.depends_on) {
    if (on_board.count(d)) {
      // The manifest starts a node once its dependencies are ready, and not at all when one
      // failed for good: After= + Requires= (a oneshot dependency is "ready" once it exited 0).
      u << "After=" << unit_of(d) << "\nRequires=" << unit_of(d) << '\n';
    } else {
      const std::string note = "node '" + n.name + "' depends on '" + d +
                               "', which runs on another board: not expressible in systemd; it "
                               "starts after the nodes of its board that the manifest starts "
                               "before it, and finds '" + d + "' on the bus";
      notes.push_back(note);
      u << "# " << note << '\n';
    }
  }
  if (n.oneshot) {
    s << "Type=oneshot\nRemainAfterExit=yes\nRestart=no\nTimeoutStartSec=600\n";
  } else {
    s << "Restart=" << (n.restart == RestartPolicy::kNever    ? "no"
                        : n.restart == RestartPolicy::kAlways ? "always"
                                                              : "on-failure")
      << '\n';
    s << "RestartSec=" << n.backoff_s << '\n';
    if (n.restart != RestartPolicy::kNever) u << "StartLimitBurst=" << n.max_restarts + 1 << '\n';
  }
  // A bus node applies its realtime: itself (its config); any other process gets it from
  // systemd before exec, as the launcher gives it (docs/realtime.md).
  if (!n.bus_args && !n.realtime.is_default()) {
    const node::RealtimeConfig& rt = n.realtime;
    if (rt.policy != node::SchedPolicy::kInherit)
      s << "CPUSchedulingPolicy=" << node::to_string(rt.policy) << '\n';
    if (rt.priority > 0) s << "CPUSchedulingPriority=" << rt.priority << '\n';
    if (!rt.cpus.empty()) {
      std::vector<std::string> c;
      for (int cpu : rt.cpus) c.push_back(std::to_string(cpu));
      s << "CPUAffinity=" << join(c, " ") << '\n';
    }
  }
  s << "ExecStartPre=/bin/mkdir -p " << p.state_dir << '\n';
  std::ostringstream o;
  o << "# node '" << n.name << "' of board '" << board << "': the manifest's start order, restart "
    << "policy and real time (emitted from " << m.path << ")\n";
  o << "[Unit]\n" << u.str() << "\n[Service]\n" << s.str();
  return o.str();
}

// A manifest of only this board's nodes, for digitus-launch on the board (the tests): the same
// command lines the units run, its board's vendor and profile, same-board dependencies.
std::string board_manifest(const Manifest& m, const std::vector<const NodeSpec*>& nodes,
                           const BoardPaths& p, const std::string& board, const BoardSpec& bs,
                           const std::set<std::string>& on_board) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "description" << YAML::Value
    << ("board '" + board + "' of " + m.path + " (digitus-launch --board " + board + " --emit)");
  e << YAML::Key << "domain" << YAML::Value << (m.domain >= 0 ? m.domain : 0);
  if (!m.dds.empty()) e << YAML::Key << "dds" << YAML::Value << m.dds;
  e << YAML::Key << "ts" << YAML::Value << m.ts;
  e << YAML::Key << "grace_s" << YAML::Value << m.grace_s;
  if (!m.plant_csv.empty()) e << YAML::Key << "plant_csv" << YAML::Value << m.plant_csv;
  e << YAML::Key << "log_dir" << YAML::Value << (fs::path(p.state_dir) / "logs").string();
  if (m.security.enabled) {  // the emitted credentials (emit_board), not the build machine's
    e << YAML::Key << "security" << YAML::Value << YAML::BeginMap << YAML::Key << "dir"
      << YAML::Value << (fs::path(p.etc_dir) / "security").string();
    if (!m.security.estop_writers.empty())
      e << YAML::Key << "estop_writers" << YAML::Value << YAML::Flow << m.security.estop_writers;
    e << YAML::EndMap;
  }
  e << YAML::Key << "boards" << YAML::Value << YAML::BeginMap << YAML::Key << board << YAML::Value
    << YAML::BeginMap;
  if (!bs.dds.empty()) e << YAML::Key << "dds" << YAML::Value << bs.dds;
  e << YAML::Key << "dds_profile" << YAML::Value
    << (fs::path(p.etc_dir) / "dds" / "{vendor}.xml").string();
  e << YAML::Key << "address" << YAML::Value << bs.address;
  e << YAML::EndMap << YAML::EndMap;
  e << YAML::Key << "nodes" << YAML::Value << YAML::BeginSeq;
  for (const NodeSpec* n : nodes) {
    e << YAML::BeginMap;
    e << YAML::Key << "name" << YAML::Value << n->name;
    if (!n->board.empty()) e << YAML::Key << "board" << YAML::Value << n->board;
    e << YAML::Key << "executable" << YAML::Value << executable_path(*n, p);
    e << YAML::Key << "args" << YAML::Value << YAML::Flow << board_args(*n, p);
    if (!n->env.empty()) e << YAML::Key << "env" << YAML::Value << n->env;
    e << YAML::Key << "restart" << YAML::Value << to_string(n->restart);
    e << YAML::Key << "max_restarts" << YAML::Value << n->max_restarts;
    e << YAML::Key << "backoff_s" << YAML::Value << n->backoff_s;
    e << YAML::Key << "backoff_max_s" << YAML::Value << n->backoff_max_s;
    std::vector<std::string> deps = after_on_board(*n, nodes, on_board);
    for (const auto& d : n->depends_on)
      if (on_board.count(d)) deps.push_back(d);
    if (!deps.empty()) e << YAML::Key << "depends_on" << YAML::Value << YAML::Flow << deps;
    if (!n->ready_log.empty()) {
      e << YAML::Key << "ready_log" << YAML::Value << n->ready_log;
      e << YAML::Key << "ready_timeout_s" << YAML::Value << n->ready_timeout_s;
    }
    if (!n->dds.empty()) e << YAML::Key << "dds" << YAML::Value << n->dds;
    if (!n->status_name.empty()) e << YAML::Key << "status_name" << YAML::Value << n->status_name;
    e << YAML::Key << "bus_args" << YAML::Value << n->bus_args;
    e << YAML::Key << "critical" << YAML::Value << n->critical;
    e << YAML::Key << "oneshot" << YAML::Value << n->oneshot;
    e << YAML::Key << "ends_run" << YAML::Value << n->ends_run;
    // A bus node's real time is in its config; any other process gets it from the launcher.
    if (!n->bus_args && !n->realtime.is_default()) {
      e << YAML::Key << "realtime" << YAML::Value << YAML::Load(n->realtime.to_yaml());
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return "# " + (fs::path(p.etc_dir) / "board.yaml").string() + ": digitus-launch " +
         (fs::path(p.etc_dir) / "board.yaml").string() + " runs this board's nodes as the " +
         "units do\n" + e.c_str() + "\n";
}

}  // namespace

std::vector<const NodeSpec*> board_nodes(const Manifest& m, const std::string& board) {
  std::map<std::string, const NodeSpec*> by_name;
  for (const auto& n : m.nodes) by_name[n.name] = &n;
  std::set<std::string> take;
  std::function<void(const NodeSpec&)> pull = [&](const NodeSpec& n) {
    for (const auto& d : n.depends_on) {
      const NodeSpec* dep = by_name.at(d);
      if (dep->board.empty() && take.insert(d).second) pull(*dep);
    }
  };
  for (const auto& n : m.nodes) {
    if (n.board == board) {
      take.insert(n.name);
      pull(n);
    }
  }
  std::vector<const NodeSpec*> out;
  for (const auto& n : m.nodes)
    if (take.count(n.name)) out.push_back(&n);
  return out;
}

std::string cyclonedds_board_xml(const std::string& self, const std::vector<std::string>& peers) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Cyclone DDS 0.10, board at " << self << " (digitus-launch --emit; DDS-NOTES.md):\n"
    << "     this address as the only interface, multicast off, unicast discovery with Peers =\n"
    << "     every board, self included. -->\n"
    << "<CycloneDDS xmlns=\"https://cdds.io/config\">\n"
    << "  <Domain id=\"any\">\n"
    << "    <General>\n"
    << "      <Interfaces>\n"
    << "        <NetworkInterface address=\"" << self << "\"/>\n"
    << "      </Interfaces>\n"
    << "      <AllowMulticast>false</AllowMulticast>\n"
    << "    </General>\n"
    << "    <Discovery>\n"
    << "      <ParticipantIndex>auto</ParticipantIndex>\n"
    << "      <!-- re-announce every second: a board that boots later is found within 1 s -->\n"
    << "      <SPDPInterval>1s</SPDPInterval>\n"
    << "      <MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>\n"
    << "      <Peers>\n";
  for (const auto& a : peers) o << "        <Peer address=\"" << a << "\"/>\n";
  o << "      </Peers>\n"
    << "    </Discovery>\n"
    << "  </Domain>\n"
    << "</CycloneDDS>\n";
  return o.str();
}

std::string fastdds_board_xml(const std::string& self, const std::vector<std::string>& peers) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Fast DDS 2.9, board at " << self << " (digitus-launch --emit; DDS-NOTES.md):\n"
    << "     builtin transports off (no shared memory, no multicast), UDPv4 on this address\n"
    << "     only, unicast locators, initial peers = every board, self included, range 20. -->\n"
    << "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
    << "  <profiles>\n"
    << "    <transport_descriptors>\n"
    << "      <transport_descriptor>\n"
    << "        <transport_id>digitus_udp_board</transport_id>\n"
    << "        <type>UDPv4</type>\n"
    << "        <interfaceWhiteList>\n"
    << "          <address>" << self << "</address>\n"
    << "        </interfaceWhiteList>\n"
    << "        <maxInitialPeersRange>20</maxInitialPeersRange>\n"
    << "      </transport_descriptor>\n"
    << "    </transport_descriptors>\n"
    << "    <participant profile_name=\"digitus_participant\">\n"
    << "      <rtps>\n"
    << "        <name>digitus</name>\n"
    << "        <useBuiltinTransports>false</useBuiltinTransports>\n"
    << "        <userTransports>\n"
    << "          <transport_id>digitus_udp_board</transport_id>\n"
    << "        </userTransports>\n"
    << "        <defaultUnicastLocatorList>\n"
    << "          <locator><udpv4><address>" << self << "</address></udpv4></locator>\n"
    << "        </defaultUnicastLocatorList>\n"
    << "        <builtin>\n"
    << "          <discovery_config>\n"  // bus::kFastDdsAnnouncementPeriodNs (participant.hpp)
    << "            <leaseAnnouncement><sec>" << bus::kFastDdsAnnouncementPeriodNs / 1'000'000'000
    << "</sec><nanosec>" << bus::kFastDdsAnnouncementPeriodNs % 1'000'000'000
    << "</nanosec></leaseAnnouncement>\n"
    << "          </discovery_config>\n"
    << "          <metatrafficUnicastLocatorList>\n"
    << "            <locator><udpv4><address>" << self << "</address></udpv4></locator>\n"
    << "          </metatrafficUnicastLocatorList>\n"
    << "          <initialPeersList>\n";
  for (const auto& a : peers)
    o << "            <locator><udpv4><address>" << a << "</address></udpv4></locator>\n";
  o << "          </initialPeersList>\n"
    << "        </builtin>\n"
    << "      </rtps>\n"
    << "    </participant>\n"
    << "  </profiles>\n"
    << "</dds>\n";
  return o.str();
}

BoardFiles emit_board(const Manifest& m, const std::string& board, const BoardPaths& paths,
                      const std::string& unit_template, const std::string& target_unit) {
  const auto bit = m.boards.find(board);
  if (bit == m.boards.end()) {
    std::string known;
    for (const auto& [k, v] : m.boards) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(m.path + ": --board '" + board + "' is not in the manifest's 'boards' (" +
                      (known.empty() ? "none defined" : "defined: " + known) + ")");
  }
  const BoardSpec& bs = bit->second;
  // Every board's address: this one's interface, all of them the unicast peers.
  std::vector<std::string> peers;
  for (const auto& [name, b] : m.boards) {
    if (b.address.empty() || !is_ipv4(b.address)) {
      throw ConfigError(m.path + ": board '" + name + "' " +
                        (b.address.empty() ? "has no 'address'"
                                           : "has address '" + b.address + "', not an IPv4 address") +
                        ": --emit needs every board's IPv4 address (boards.<name>.address, e.g. "
                        "10.200.0.1) for unicast discovery");
    }
    peers.push_back(b.address);
  }
  const auto nodes = board_nodes(m, board);
  if (nodes.empty()) {
    throw ConfigError(m.path + ": board '" + board + "' runs no node (no node has 'board: " +
                      board + "')");
  }
  std::set<std::string> on_board;
  for (const NodeSpec* n : nodes) on_board.insert(n->name);

  BoardFiles out;
  std::set<std::string> vendors;
  for (const NodeSpec* n : nodes)
    if (n->bus_args) vendors.insert(vendor_of(m, *n));
  if (vendors.count("")) {  // a node without a vendor runs the default one: give it both
    vendors.erase("");
    vendors.insert({"fastdds", "cyclonedds"});
  }
  for (const auto& v : vendors) {
    if (v == "cyclonedds") {
      out.files.push_back({"etc/dds/cyclonedds.xml", cyclonedds_board_xml(bs.address, peers)});
    } else if (v == "fastdds") {
      out.files.push_back({"etc/dds/fastdds.xml", fastdds_board_xml(bs.address, peers)});
    } else {
      throw ConfigError(m.path + ": board '" + board + "': vendor '" + v +
                        "' has no board XML (allowed: fastdds, cyclonedds)");
    }
  }

  std::ostringstream be;
  be << "# " << paths.etc_dir << "/board.env of board '" << board << "' at " << bs.address
     << " (digitus-launch " << m.path << " --board " << board << " --emit), read by every\n"
     << "# node unit before its own env file (deploy/systemd/digitus@.service, docs/bus.md)\n"
     << "DIGITUS_BOARD=" << board << '\n';
  if (!bs.dds.empty() || !m.dds.empty()) be << "DIGITUS_DDS=" << (bs.dds.empty() ? m.dds : bs.dds) << '\n';
  be << "DIGITUS_DDS_DOMAIN=" << (m.domain >= 0 ? m.domain : 0) << '\n'
     << "DIGITUS_DDS_PROFILE=" << (fs::path(paths.etc_dir) / "dds" / "{vendor}.xml").string() << '\n';
  for (const auto& [k, v] : bs.env) {
    check_chars(v, kValueForbidden, m.path + ": board '" + board + "', env " + k);
    be << k << "=\"" << v << "\"\n";
  }
  out.files.push_back({"etc/board.env", be.str()});

  if (m.security.enabled) {
    for (const NodeSpec* n : nodes)
      if (n->bus_args) add_credentials(m, n->name, true, out.files);
    add_credentials(m, "monitor", false, out.files);  // digitus-launch's monitor, if made
  }
  for (const NodeSpec* n : nodes) {
    out.files.push_back({"etc/" + n->name + ".env", node_env(m, *n, paths, board)});
    if (n->bus_args) out.files.push_back({"etc/" + n->name + ".yaml", node_config(m, *n, board)});
    out.files.push_back({"units/" + unit_of(n->name) + ".d/10-manifest.conf",
                         node_dropin(m, *n, paths, board, nodes, on_board, out.notes)});
    out.units.push_back(unit_of(n->name));
  }
  out.units.push_back("digitus.target");
  out.files.push_back({"etc/board.yaml", board_manifest(m, nodes, paths, board, bs, on_board)});
  out.files.push_back(
      {"units/digitus@.service", replace_all(unit_template, "/etc/digitus", paths.etc_dir)});
  out.files.push_back({"units/digitus.target", target_unit});
  std::string list;
  for (const auto& u : out.units) list += u + '\n';
  out.files.push_back({"etc/units.txt", list});
  return out;
}

namespace {
void write_file(const fs::path& p, const std::string& text, bool secret) {
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw FileError("cannot create folder '" + p.parent_path().string() + "': " + ec.message());
  if (secret) {  // owner-only before the key is in it
    std::ofstream(p).close();
    fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write, ec);
    if (ec) throw FileError("cannot restrict '" + p.string() + "': " + ec.message());
  }
  std::ofstream o(p, std::ios::binary | std::ios::trunc);
  o << text;
  o.close();
  if (!o) throw FileError("cannot write '" + p.string() + "'");
}

fs::path under(const std::string& root, const std::string& abs) {
  return fs::path(root) / fs::path(abs).relative_path();
}
}  // namespace

void write_board_files(const BoardFiles& files, const std::string& dir) {
  for (const auto& f : files.files) write_file(fs::path(dir) / f.path, f.text, f.secret);
}

void install_board_files(const BoardFiles& files, const BoardPaths& paths,
                         const std::string& root) {
  for (const auto& f : files.files) {
    const bool etc = f.path.rfind("etc/", 0) == 0;
    const std::string rel = f.path.substr(etc ? 4 : 6);  // "etc/" or "units/"
    write_file(under(root, etc ? paths.etc_dir : paths.unit_dir) / rel, f.text, f.secret);
  }
  std::vector<std::string> argv_s{"systemctl", "--root=" + root, "enable", "--quiet"};
  argv_s.insert(argv_s.end(), files.units.begin(), files.units.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int e = posix_spawnp(&pid, "systemctl", nullptr, nullptr, argv.data(), environ); e != 0)
    throw RunTimeError(std::string("cannot run systemctl: ") + std::strerror(e));
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw RunTimeError("systemctl --root=" + root + " enable " + join(files.units, " ") +
                       " failed (status " + std::to_string(status) + ")");
  }
}

}  // namespace digitus::launch
