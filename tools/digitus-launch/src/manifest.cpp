#include "digitus/launch/manifest.hpp"

#include <cstdlib>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"

namespace digitus::launch {

const char* to_string(RestartPolicy p) {
  switch (p) {
    case RestartPolicy::kNever: return "never";
    case RestartPolicy::kOnFailure: return "on-failure";
    case RestartPolicy::kAlways: return "always";
  }
  return "?";
}

std::string expand(const std::string& s, const Variables& vars, const std::string& where) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    if (s.compare(i, 2, "${") == 0) {
      const std::size_t end = s.find('}', i + 2);
      if (end == std::string::npos) throw ConfigError(where + ": unterminated '${' in '" + s + "'");
      std::string name = s.substr(i + 2, end - i - 2);
      std::optional<std::string> fallback;  // ${NAME:-default}
      if (const auto d = name.find(":-"); d != std::string::npos) {
        fallback = name.substr(d + 2);
        name.resize(d);
      }
      if (auto it = vars.find(name); it != vars.end()) {
        out += it->second;
      } else if (const char* e = std::getenv(name.c_str())) {
        out += e;
      } else if (fallback) {
        out += *fallback;
      } else {
        std::string known;
        for (const auto& [k, v] : vars) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError(where + ": unknown variable '${" + name + "}' (known: " + known +
                          ", or any environment variable)");
      }
      i = end + 1;
    } else {
      out += s[i++];
    }
  }
  return out;
}

namespace {

struct Ctx {
  std::string origin;
  const Variables& vars;
  std::string at(const YAML::Node& n) const {
    return origin + ":" + std::to_string(n.Mark().line + 1);
  }
};

// A mapping's key as a name; a list or map as a key ("? [a]: x") is refused.
std::string key_name(const Ctx& c, const YAML::Node& k) {
  if (!k.IsScalar())
    throw ConfigError(c.at(k) + ": a key must be a plain name, not a list or a mapping");
  return k.as<std::string>();
}

void check_keys(const Ctx& c, const YAML::Node& map, const std::string& what,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) throw ConfigError(c.at(map) + ": " + what + " must be a mapping");
  for (const auto& kv : map) {
    const std::string k = key_name(c, kv.first);
    if (!allowed.count(k)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(c.at(kv.first) + ": unknown field '" + k + "' in " + what +
                        " (allowed: " + list + ")");
    }
  }
}

// A number or flag may be a variable (`ts: ${TS:-0.01}`): it is expanded, then converted.
template <class T>
T scalar(const Ctx& c, const YAML::Node& n, const std::string& field, const char* kind) {
  std::string shown;
  try {
    if (n.IsScalar() && n.Scalar().find("${") != std::string::npos) {
      shown = expand(n.Scalar(), c.vars, c.at(n) + ": field '" + field + "'");
      return YAML::Node(shown).as<T>();
    }
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(c.at(n) + ": field '" + field + "'" +
                      (shown.empty() ? "" : " = '" + shown + "'") + " must be " + kind);
  }
}

std::string str(const Ctx& c, const YAML::Node& n, const std::string& field) {
  if (!n.IsScalar()) throw ConfigError(c.at(n) + ": field '" + field + "' must be a string");
  return expand(n.as<std::string>(), c.vars, c.at(n) + ": field '" + field + "'");
}

double nonneg(const Ctx& c, const YAML::Node& n, const std::string& field) {
  const double v = scalar<double>(c, n, field, "a number");
  if (!(v >= 0)) throw ConfigError(c.at(n) + ": field '" + field + "' = " + std::to_string(v) +
                                   " must be >= 0");
  return v;
}

std::vector<std::string> str_list(const Ctx& c, const YAML::Node& n, const std::string& field) {
  std::vector<std::string> out;
  if (n.IsScalar()) {
    out.push_back(str(c, n, field));
  } else if (n.IsSequence()) {
    for (const auto& e : n) out.push_back(str(c, e, field));
  } else {
    throw ConfigError(c.at(n) + ": field '" + field + "' must be a list of strings");
  }
  return out;
}

std::map<std::string, std::string> str_map(const Ctx& c, const YAML::Node& n,
                                           const std::string& field) {
  if (!n.IsMap()) throw ConfigError(c.at(n) + ": field '" + field + "' must be a mapping");
  std::map<std::string, std::string> out;
  for (const auto& kv : n) out[key_name(c, kv.first)] = str(c, kv.second, field);
  return out;
}

NodeSpec parse_node(const Ctx& c, const YAML::Node& n) {
  check_keys(c, n, "a node",
             {"name", "executable", "args", "env", "board", "restart", "max_restarts",
              "backoff_s", "backoff_max_s", "depends_on", "ready_log", "ready_timeout_s",
              "bus_args", "critical", "status_name", "dds", "ends_run", "oneshot", "realtime"});
  NodeSpec s;
  s.line = n.Mark().line + 1;
  if (!n["name"]) throw ConfigError(c.at(n) + ": a node needs a 'name'");
  if (!n["executable"]) throw ConfigError(c.at(n) + ": a node needs an 'executable'");
  s.name = str(c, n["name"], "name");
  if (s.name.empty() || s.name.find_first_of("/ \t") != std::string::npos) {
    throw ConfigError(c.at(n["name"]) + ": node name '" + s.name +
                      "' must be non-empty, without '/' or blanks (it names the log file)");
  }
  s.executable = str(c, n["executable"], "executable");
  if (n["args"]) s.args = str_list(c, n["args"], "args");
  if (n["env"]) s.env = str_map(c, n["env"], "env");
  if (n["board"]) s.board = str(c, n["board"], "board");
  if (n["restart"]) {
    const std::string p = str(c, n["restart"], "restart");
    if (p == "never") s.restart = RestartPolicy::kNever;
    else if (p == "on-failure") s.restart = RestartPolicy::kOnFailure;
    else if (p == "always") s.restart = RestartPolicy::kAlways;
    else throw ConfigError(c.at(n["restart"]) + ": field 'restart' = '" + p +
                           "' (allowed: never, on-failure, always)");
  }
  if (n["max_restarts"]) {
    s.max_restarts = scalar<int>(c, n["max_restarts"], "max_restarts", "an integer");
    if (s.max_restarts < 0) throw ConfigError(c.at(n["max_restarts"]) +
                                              ": field 'max_restarts' must be >= 0");
  }
  if (n["backoff_s"]) s.backoff_s = nonneg(c, n["backoff_s"], "backoff_s");
  if (n["backoff_max_s"]) s.backoff_max_s = nonneg(c, n["backoff_max_s"], "backoff_max_s");
  if (n["depends_on"]) s.depends_on = str_list(c, n["depends_on"], "depends_on");
  if (n["ready_log"]) s.ready_log = str(c, n["ready_log"], "ready_log");
  if (n["ready_timeout_s"]) s.ready_timeout_s = nonneg(c, n["ready_timeout_s"], "ready_timeout_s");
  if (n["bus_args"]) s.bus_args = scalar<bool>(c, n["bus_args"], "bus_args", "true or false");
  if (n["critical"]) s.critical = scalar<bool>(c, n["critical"], "critical", "true or false");
  if (n["dds"]) s.dds = str(c, n["dds"], "dds");
  if (n["oneshot"]) s.oneshot = scalar<bool>(c, n["oneshot"], "oneshot", "true or false");
  if (n["ends_run"]) s.ends_run = scalar<bool>(c, n["ends_run"], "ends_run", "true or false");
  if (n["status_name"]) s.status_name = str(c, n["status_name"], "status_name");
  if (n["realtime"]) {
    s.realtime = node::realtime_from_yaml(n["realtime"], c.origin);
    // Process-wide settings a Digitus node applies itself: neither survives exec, so the
    // launcher cannot give them to another program.
    const char* own = s.realtime.lock_memory ? "lock_memory"
                      : s.realtime.cpu_latency_us ? "cpu_latency_us"
                                                  : nullptr;
    if (own && !s.bus_args)
      throw ConfigError(c.at(n["realtime"]) + ": realtime." + own +
                        " needs a Digitus node (bus_args: true), which applies it itself: "
                        "memory locks and PM QoS requests do not survive exec");
  }
  return s;
}

/// Dependencies first, manifest order otherwise (stable); throws on a cycle.
std::vector<NodeSpec> start_order(const std::string& origin, std::vector<NodeSpec> nodes) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < nodes.size(); ++i) index[nodes[i].name] = i;
  std::vector<int> state(nodes.size(), 0);  // 0 new, 1 visiting, 2 done
  std::vector<NodeSpec> out;
  std::function<void(std::size_t, std::string)> visit = [&](std::size_t i, std::string path) {
    if (state[i] == 2) return;
    path += (path.empty() ? "" : " -> ") + nodes[i].name;
    if (state[i] == 1) {
      throw ConfigError(origin + ":" + std::to_string(nodes[i].line) +
                        ": dependency cycle: " + path);
    }
    state[i] = 1;
    for (const auto& d : nodes[i].depends_on) visit(index.at(d), path);
    state[i] = 2;
    out.push_back(nodes[i]);
  };
  for (std::size_t i = 0; i < nodes.size(); ++i) visit(i, "");
  return out;
}

}  // namespace

// `security: {enabled, dir, estop_writers, roles}` (docs/security.md); present = enabled
// unless `enabled: false`.
SecuritySpec parse_security(const Ctx& c, const YAML::Node& n) {
  check_keys(c, n, "'security'", {"enabled", "dir", "estop_writers", "roles"});
  SecuritySpec s;
  if (n["enabled"]) {  // a string, so that "${SECURITY:-on}" works
    const std::string e = str(c, n["enabled"], "enabled");
    if (e == "on" || e == "true" || e == "yes") {
      s.enabled = true;
    } else if (e == "off" || e == "false" || e == "no") {
      s.enabled = false;
    } else {
      throw ConfigError(c.at(n["enabled"]) + ": field 'enabled' = '" + e +
                        "' (allowed: on, off, true, false)");
    }
  } else {
    s.enabled = true;
  }
  if (n["dir"]) s.dir = str(c, n["dir"], "dir");
  if (s.enabled && s.dir.empty())
    throw ConfigError(c.at(n) + ": 'security' needs 'dir' (the digitus-pki output directory)");
  if (n["estop_writers"]) s.estop_writers = str_list(c, n["estop_writers"], "estop_writers");
  if (n["roles"]) s.roles = str_map(c, n["roles"], "roles");
  return s;
}

Manifest parse_manifest(const std::string& yaml_text, const std::string& origin,
                        const Variables& vars) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FileError(origin + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " +
                    e.msg);
  }
  const Ctx c{origin, vars};
  if (!root.IsMap()) throw ConfigError(origin + ": a manifest is a mapping with a 'nodes' list");
  check_keys(c, root, "the manifest",
             {"description", "dds", "domain", "duration_s", "grace_s", "ts", "plant_csv",
              "log_dir", "bin_dirs", "boards", "nodes", "security"});
  Manifest m;
  m.path = origin;
  if (root["description"]) m.description = str(c, root["description"], "description");
  if (root["dds"]) m.dds = str(c, root["dds"], "dds");
  if (root["domain"]) {
    m.domain = scalar<int>(c, root["domain"], "domain", "an integer");
    if (m.domain < 0 || m.domain > 232) {
      throw ConfigError(c.at(root["domain"]) + ": field 'domain' = " + std::to_string(m.domain) +
                        " (allowed: 0..232)");
    }
  }
  if (root["duration_s"]) m.duration_s = nonneg(c, root["duration_s"], "duration_s");
  if (root["grace_s"]) m.grace_s = nonneg(c, root["grace_s"], "grace_s");
  if (root["ts"]) {
    m.ts = scalar<double>(c, root["ts"], "ts", "a number");
    if (!(m.ts > 0)) throw ConfigError(c.at(root["ts"]) + ": field 'ts' must be > 0 (seconds)");
  }
  if (root["plant_csv"]) m.plant_csv = str(c, root["plant_csv"], "plant_csv");
  if (root["log_dir"]) m.log_dir = str(c, root["log_dir"], "log_dir");
  if (root["bin_dirs"]) m.bin_dirs = str_list(c, root["bin_dirs"], "bin_dirs");
  if (root["boards"]) {
    const YAML::Node b = root["boards"];
    if (!b.IsMap()) throw ConfigError(c.at(b) + ": field 'boards' must be a mapping");
    for (const auto& kv : b) {
      check_keys(c, kv.second, "board '" + key_name(c, kv.first) + "'",
                 {"dds", "dds_profile", "env", "address"});
      BoardSpec bs;
      if (kv.second["dds"]) bs.dds = str(c, kv.second["dds"], "dds");
      if (kv.second["dds_profile"]) bs.dds_profile = str(c, kv.second["dds_profile"], "dds_profile");
      if (kv.second["env"]) bs.env = str_map(c, kv.second["env"], "env");
      if (kv.second["address"]) bs.address = str(c, kv.second["address"], "address");
      m.boards[key_name(c, kv.first)] = bs;
    }
  }
  if (root["security"]) m.security = parse_security(c, root["security"]);
  const YAML::Node nodes = root["nodes"];
  if (!nodes || !nodes.IsSequence() || nodes.size() == 0) {
    throw ConfigError(origin + ": the manifest needs a non-empty 'nodes' list");
  }
  std::vector<NodeSpec> specs;
  std::set<std::string> names;
  for (const auto& n : nodes) {
    NodeSpec s = parse_node(c, n);
    if (!names.insert(s.name).second) {
      throw ConfigError(c.at(n) + ": duplicate node name '" + s.name + "'");
    }
    if (!s.board.empty() && !m.boards.count(s.board)) {
      throw ConfigError(c.at(n) + ": node '" + s.name + "' names board '" + s.board +
                        "', which the 'boards' section does not define");
    }
    specs.push_back(std::move(s));
  }
  for (const auto& s : specs) {
    for (const auto& d : s.depends_on) {
      if (!names.count(d)) {
        throw ConfigError(origin + ":" + std::to_string(s.line) + ": node '" + s.name +
                          "' depends on '" + d + "', which is not a node of this manifest");
      }
    }
  }
  m.nodes = start_order(origin, std::move(specs));
  return m;
}

Manifest load_manifest(const std::string& path, const Variables& vars) {
  std::ifstream in(path);
  if (!in) throw FileError("manifest '" + path + "' cannot be opened");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_manifest(ss.str(), path, vars);
}

}  // namespace digitus::launch
