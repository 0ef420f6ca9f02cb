// digitus-pki: the DDS Security credentials of a manifest (docs/security.md).
//
// From a deploy manifest (and extra --identity NAME=ROLE entries) it makes, with the openssl
// command: an identity CA and a permissions CA; per identity an EC P-256 key and a certificate
// signed by the identity CA; one governance document and one permissions document per
// identity, both S/MIME-signed by the permissions CA (DDS Security 1.1, sections 9.3.2 and
// 9.4.1). Each identity gets a self-contained directory OUT/<name>/ that a node takes with
// `--security OUT/<name>`. Output paths are fixed: see docs/security.md.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include "digitus/common/error.hpp"
#include "digitus/common/exit_code.hpp"
#include "digitus/launch/manifest.hpp"

namespace fs = std::filesystem;

namespace {

using digitus::ConfigError;
using digitus::FileError;
using digitus::RunTimeError;

constexpr const char* kTool = "digitus-pki";
constexpr const char* kMarker = ".digitus-pki";  // marks a directory this tool may rewrite

// The DDS topics (nodes/bus/src/topics.cpp) each role may publish. Every role may subscribe
// to every topic; what protects the state is that only authenticated participants join.
const std::map<std::string, std::vector<std::string>>& role_topics() {
  static const std::map<std::string, std::vector<std::string>> r = {
      {"finger", {"finger/command", "system/status"}},
      {"gateway",
       {"plant/actuation", "finger/state", "system/gateway", "hand/touch", "sim/clock",
        "system/status"}},
      {"intent", {"intent/grasp", "system/status"}},
      {"trajectory", {"trajectory/window", "system/status"}},
      {"plant", {"plant/encoder", "sim/clock", "system/status"}},
      {"emg", {"emg/frames", "system/status"}},
      {"estop", {"system/estop"}},
      {"bench", {"bench/*"}},  // digitus-bench-bus's own topics
      {"monitor", {}},         // digitus-launch's bus monitor, digitus-topic echo: reads only
  };
  return r;
}

// A bus node's role from its executable (the manifest's security.roles wins).
std::string role_of_executable(const std::string& exe) {
  static const std::map<std::string, std::string> by_exe = {
      {"digitus-finger", "finger"},         {"digitus-gateway", "gateway"},
      {"digitus-intent", "intent"},         {"digitus-trajectory", "trajectory"},
      {"digitus-plant", "plant"},           {"digitus-emg-source", "emg"},
      {"digitus-topic", "monitor"},
  };
  const auto it = by_exe.find(fs::path(exe).filename().string());
  return it == by_exe.end() ? "" : it->second;
}

std::string allowed_roles() {
  std::string s;
  for (const auto& [k, v] : role_topics()) s += (s.empty() ? "" : ", ") + k;
  return s;
}

// Runs openssl with argv (no shell); throws RunTimeError with its output on failure.
void openssl(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  std::string exe = "openssl";
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw RunTimeError("fork failed for openssl");
  if (pid == 0) {
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f != nullptr) dup2(fileno(stdout), STDERR_FILENO);
    execvp("openssl", argv.data());
    std::perror("exec openssl");
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream in(log);
    std::stringstream out;
    out << in.rdbuf();
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw RunTimeError(cmd + " failed" +
                       (WIFEXITED(status) && WEXITSTATUS(status) == 127
                            ? " (openssl not installed? deploy/install-deps.sh)"
                            : "") +
                       ":\n" + out.str());
  }
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw FileError("cannot write '" + p.string() + "'");
}

// Governance (DDS Security 1.1, 9.4.1.2): no unauthenticated participant; discovery and
// liveliness encrypted; the commanding topics signed and encrypted (metadata = submessage,
// data = payload); every other topic signed (metadata SIGN), payload in clear.
std::string governance_xml() {
  struct Rule {
    const char* topic;
    const char* metadata;
    const char* data;
  };
  const std::vector<Rule> rules = {
      {"finger/command", "ENCRYPT", "ENCRYPT"}, {"plant/actuation", "ENCRYPT", "ENCRYPT"},
      {"intent/grasp", "ENCRYPT", "ENCRYPT"},   {"system/estop", "ENCRYPT", "ENCRYPT"},
      {"finger/state", "SIGN", "NONE"},         {"trajectory/window", "SIGN", "NONE"},
      {"*", "SIGN", "NONE"},
  };
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n    <domain_rule>\n"
       "      <domains><id_range><min>0</min><max>230</max></id_range></domains>\n"
       "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
       "      <topic_access_rules>\n";
  for (const Rule& r : rules) {
    x << "        <topic_rule>\n"
      << "          <topic_expression>" << r.topic << "</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>true</enable_read_access_control>\n"
      << "          <enable_write_access_control>true</enable_write_access_control>\n"
      << "          <metadata_protection_kind>" << r.metadata << "</metadata_protection_kind>\n"
      << "          <data_protection_kind>" << r.data << "</data_protection_kind>\n"
      << "        </topic_rule>\n";
  }
  x << "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return x.str();
}

// Permissions (DDS Security 1.1, 9.4.1.3): one grant for the identity's subject name, the
// role's topics to publish, every topic to subscribe, default DENY.
std::string permissions_xml(const std::string& name, const std::string& cn,
                            const std::vector<std::string>& publish) {
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n  <permissions>\n"
    << "    <grant name=\"" << name << "\">\n"
    << "      <subject_name>CN=" << cn << ",O=Digitus</subject_name>\n"
    << "      <validity><not_before>2020-01-01T00:00:00</not_before>"
       "<not_after>2099-12-31T23:59:59</not_after></validity>\n";
  if (!publish.empty()) {
    x << "      <allow_rule>\n"
         "        <domains><id_range><min>0</min><max>230</max></id_range></domains>\n"
         "        <publish><topics>\n";
    for (const auto& t : publish) x << "          <topic>" << t << "</topic>\n";
    x << "        </topics></publish>\n      </allow_rule>\n";
  }
  x << "      <allow_rule>\n"
       "        <domains><id_range><min>0</min><max>230</max></id_range></domains>\n"
       "        <subscribe><topics><topic>*</topic></topics></subscribe>\n"
       "      </allow_rule>\n"
       "      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x.str();
}

// The first octet of the participant GUID prefix a certificate gives on both vendors: the
// builtin authentication plugin derives the prefix from SHA-256 of the DER subject name
// (DDS Security 1.1, 9.3.3: bit 0 = 1, then the hash's first 47 bits), so 0x80 | (H[0] >> 1).
// `request`: a certificate signing request (true) or a certificate.
int guid_first_octet(const fs::path& file, bool request) {
  FILE* f = std::fopen(file.c_str(), "r");
  if (f == nullptr) throw FileError("cannot read '" + file.string() + "'");
  X509_REQ* req = request ? PEM_read_X509_REQ(f, nullptr, nullptr, nullptr) : nullptr;
  X509* x = request ? nullptr : PEM_read_X509(f, nullptr, nullptr, nullptr);
  std::fclose(f);
  const X509_NAME* subject = request ? (req ? X509_REQ_get_subject_name(req) : nullptr)
                                     : (x ? X509_get_subject_name(x) : nullptr);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int n = 0;
  const int ok = subject ? X509_NAME_digest(subject, EVP_sha256(), md, &n) : 0;
  X509_REQ_free(req);
  X509_free(x);
  if (ok != 1 || n < 1) throw RunTimeError("cannot hash the subject of '" + file.string() + "'");
  return 0x80 | (md[0] >> 1);
}

// Cross-vendor handshakes work only when the Fast DDS participant has the higher GUID
// (Fast DDS 2.9 begins the handshake when its GUID is the lower one, and Cyclone 0.10 cannot
// parse that request: cyclonedds #701, #1547; docs/security.md). So a Fast DDS identity gets
// a first prefix octet in 0xc0..0xff and a Cyclone one in 0x80..0xbf: every Fast DDS
// participant is above every Cyclone one. "" = no constraint.
bool in_guid_class(int octet, const std::string& vendor) {
  if (vendor == "fastdds") return octet >= 0xc0;
  if (vendor == "cyclonedds") return octet < 0xc0;
  return true;
}

void check_name(const std::string& name, const std::string& where) {
  if (name.empty() || name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                             "0123456789_-") != std::string::npos)
    throw ConfigError(where + ": identity name '" + name +
                      "' must be letters, digits, '_' or '-' (it is a directory and a CN)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"digitus-pki: DDS Security CAs, certificates, governance and permissions of a "
               "manifest (docs/security.md)"};
  std::string manifest_path, out, build_dir = DIGITUS_PKI_BUILD_DIR, out_dir = "out";
  std::vector<std::string> sets, extra, expired, revoked;
  int days = 365;
  app.add_option("manifest", manifest_path,
                 "deploy manifest (its bus nodes get identities; roles by executable or "
                 "security.roles; security.estop_writers may write system/estop, and get an "
                 "identity of their own when they are not nodes)");
  app.add_option("--out", out, "output directory (default: the manifest's security.dir)");
  app.add_option("--identity", extra,
                 "extra identity NAME=ROLE (repeatable), e.g. estop_button=estop; roles: " +
                     allowed_roles());
  app.add_option("--expired", expired,
                 "issue NAME's certificate valid 2020-01-01..2020-01-02 only (tests)");
  app.add_option("--revoke", revoked,
                 "revoke NAME's certificate: listed in identity_crl.pem, copied to every "
                 "identity (tests)");
  app.add_option("--days", days, "certificate lifetime in days (1..3650)")
      ->capture_default_str()
      ->check(CLI::Range(1, 3650));
  app.add_option("--set", sets, "manifest variable NAME=VALUE (as digitus-launch --set)");
  app.add_option("--build-dir", build_dir, "${BUILD_DIR} of the manifest")->capture_default_str();
  app.add_option("--out-dir", out_dir, "${OUT_DIR} of the manifest")->capture_default_str();
  if (const int rc = digitus::parse_command_line(app, argc, argv, kTool); rc >= 0) return rc;
  return digitus::run_main(kTool, [&]() -> int {
    // identity name -> role, in a fixed order; identity name -> vendor ("" = not known)
    std::map<std::string, std::string> ids;
    std::map<std::string, std::string> vendor_of;
    std::set<std::string> estop;
    if (!manifest_path.empty()) {
      digitus::launch::Variables vars{
          {"MANIFEST_DIR", fs::absolute(manifest_path).parent_path().string()},
          {"SOURCE_DIR", DIGITUS_PKI_SOURCE_DIR},
          {"BUILD_DIR", build_dir},
          {"OUT_DIR", out_dir}};
      for (const auto& kv : sets) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw ConfigError("--set '" + kv + "': wanted NAME=VALUE");
        vars[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
      const digitus::launch::Manifest m = digitus::launch::load_manifest(manifest_path, vars);
      if (out.empty()) out = m.security.dir;
      for (const auto& [name, role] : m.security.roles) {
        bool found = false;
        for (const auto& n : m.nodes) found = found || n.name == name;
        if (!found)
          throw ConfigError(manifest_path + ": security.roles names '" + name +
                            "', which is not a node of the manifest");
        if (!role_topics().count(role))
          throw ConfigError(manifest_path + ": security.roles: role '" + role + "' of '" +
                            name + "' is unknown (allowed: " + allowed_roles() + ")");
      }
      for (const auto& n : m.nodes) {
        if (!n.bus_args) continue;  // not a bus participant (e.g. a oneshot model fit)
        const auto r = m.security.roles.find(n.name);
        const std::string role =
            r != m.security.roles.end() ? r->second : role_of_executable(n.executable);
        if (role.empty())
          throw ConfigError(manifest_path + ":" + std::to_string(n.line) + ": node '" + n.name +
                            "' (executable '" + n.executable +
                            "') has no DDS Security role; give it one in security.roles "
                            "(allowed: " + allowed_roles() + ")");
        check_name(n.name, manifest_path + ":" + std::to_string(n.line));
        ids[n.name] = role;
        // The launcher's rule (docs/launch.md): node > board > manifest. Only a mixed
        // manifest needs the vendors; one-vendor runs (and --dds overrides) need none.
        std::string v = m.dds;
        if (!n.board.empty() && !m.boards.at(n.board).dds.empty()) v = m.boards.at(n.board).dds;
        if (!n.dds.empty()) v = n.dds;
        vendor_of[n.name] = v;
      }
      ids["monitor"] = "monitor";  // digitus-launch's own participant
      vendor_of["monitor"] = m.dds;
      // An e-stop writer that is not a node (a button, digitus-topic pub) gets its own
      // identity with the estop role; a node named here may also write system/estop.
      for (const auto& e : m.security.estop_writers) {
        check_name(e, manifest_path + ": security.estop_writers");
        if (!ids.count(e)) ids[e] = "estop";
        estop.insert(e);
      }
    }
    for (const auto& e : extra) {
      const auto eq = e.find('=');
      if (eq == std::string::npos || eq == 0)
        throw ConfigError("--identity '" + e + "': wanted NAME=ROLE[@VENDOR] (roles: " +
                          allowed_roles() + ")");
      const std::string name = e.substr(0, eq);
      std::string role = e.substr(eq + 1), vendor;
      if (const auto at = role.find('@'); at != std::string::npos) {
        vendor = role.substr(at + 1);
        role = role.substr(0, at);
        if (vendor != "fastdds" && vendor != "cyclonedds")
          throw ConfigError("--identity '" + e + "': vendor '" + vendor +
                            "' (allowed: fastdds, cyclonedds)");
        vendor_of[name] = vendor;
      }
      check_name(name, "--identity");
      if (!role_topics().count(role))
        throw ConfigError("--identity '" + e + "': role '" + role + "' is unknown (allowed: " +
                          allowed_roles() + ")");
      if (ids.count(name) && ids[name] != role)
        throw ConfigError("--identity '" + e + "': '" + name + "' already has role '" +
                          ids[name] + "'");
      ids[name] = role;
    }
    if (ids.empty())
      throw ConfigError("no identities: give a manifest with bus nodes or --identity NAME=ROLE");
    for (const auto* list : {&expired, &revoked})
      for (const auto& e : *list)
        if (!ids.count(e))
          throw ConfigError("--expired/--revoke '" + e + "': not an identity (known: the "
                            "manifest's bus nodes, monitor, and --identity names)");
    if (out.empty())
      throw ConfigError("no output directory: give --out or the manifest's security.dir");

    // A fresh tree every run; only a directory this tool made (or an empty one) is rewritten.
    const fs::path root = fs::absolute(out);
    if (fs::exists(root)) {
      if (!fs::is_directory(root))
        throw FileError("--out '" + out + "' exists and is not a directory");
      if (!fs::is_empty(root) && !fs::exists(root / kMarker))
        throw FileError("--out '" + out + "' is not empty and was not made by digitus-pki; "
                        "refusing to overwrite it");
      fs::remove_all(root);
    }
    const fs::path ca = root / "ca";
    fs::create_directories(ca / "newcerts");
    write_file(root / kMarker, "made by digitus-pki; rewritten on every run\n");
    const fs::path log = ca / "openssl.log";
    write_file(ca / "req.cnf",
               "[ req ]\ndistinguished_name = dn\nprompt = no\n[ dn ]\nO = Digitus\n"
               "[ v3_ca ]\nbasicConstraints = critical, CA:TRUE\n"
               "keyUsage = critical, keyCertSign, cRLSign, digitalSignature\nsubjectKeyIdentifier = hash\n");
    write_file(ca / "ca.cnf",
               "[ ca ]\ndefault_ca = identity\n[ identity ]\ndir = " + ca.string() +
                   "\ndatabase = $dir/index.txt\nnew_certs_dir = $dir/newcerts\n"
                   "serial = $dir/serial\ncrlnumber = $dir/crlnumber\n"
                   "certificate = $dir/identity_ca.pem\nprivate_key = $dir/identity_ca.key\n"
                   "default_md = sha256\npolicy = any\nunique_subject = no\n"
                   "x509_extensions = leaf\ndefault_crl_days = 3650\n"
                   "[ any ]\norganizationName = supplied\ncommonName = supplied\n"
                   "[ leaf ]\nbasicConstraints = critical, CA:FALSE\n"
                   "keyUsage = critical, digitalSignature, keyAgreement\n");
    write_file(ca / "index.txt", "");
    write_file(ca / "serial", "1000\n");
    write_file(ca / "crlnumber", "1000\n");
    const std::vector<std::string> ec = {"-algorithm", "EC", "-pkeyopt",
                                         "ec_paramgen_curve:P-256"};
    auto genkey = [&](const fs::path& key) {
      std::vector<std::string> a = {"genpkey"};
      a.insert(a.end(), ec.begin(), ec.end());
      a.insert(a.end(), {"-out", key.string()});
      openssl(a, log);
    };
    for (const char* which : {"identity_ca", "permissions_ca"}) {
      genkey(ca / (std::string(which) + ".key"));
      openssl({"req", "-config", (ca / "req.cnf").string(), "-x509", "-new", "-key",
               (ca / (std::string(which) + ".key")).string(), "-subj",
               std::string("/O=Digitus/CN=Digitus ") +
                   (std::string(which) == "identity_ca" ? "Identity" : "Permissions") + " CA",
               "-extensions", "v3_ca", "-days", "3650", "-sha256", "-out",
               (ca / (std::string(which) + ".pem")).string()},
              log);
    }
    auto smime_sign = [&](const fs::path& in, const fs::path& signed_out) {
      openssl({"smime", "-sign", "-text", "-in", in.string(), "-out", signed_out.string(),
               "-signer", (ca / "permissions_ca.pem").string(), "-inkey",
               (ca / "permissions_ca.key").string()},
              log);
    };
    write_file(root / "governance.xml", governance_xml());
    smime_sign(root / "governance.xml", root / "governance.p7s");

    const std::set<std::string> expired_set(expired.begin(), expired.end());
    for (const auto& [name, role] : ids) {
      const fs::path d = root / name;
      fs::create_directories(d);
      genkey(d / "key.pem");
      // The subject is CN=<name>, or CN=<name>.<k> with the first k that puts the GUID in
      // its vendor's class (in_guid_class); the subject alone decides, so k is the same on
      // every run.
      const std::string vendor = vendor_of.count(name) ? vendor_of.at(name) : "";
      std::string cn = name;
      const fs::path csr = ca / (name + ".csr");
      for (int k = 0;; ++k) {
        cn = k == 0 ? name : name + "." + std::to_string(k);
        openssl({"req", "-config", (ca / "req.cnf").string(), "-new", "-key",
                 (d / "key.pem").string(), "-subj", "/O=Digitus/CN=" + cn, "-out", csr.string()},
                log);
        if (in_guid_class(guid_first_octet(csr, true), vendor)) break;
        if (k > 64) throw RunTimeError("no subject for '" + name + "' in its GUID class");
      }
      // -preserveDN: the certificate's subject is the request's, octet for octet.
      std::vector<std::string> a = {"ca", "-batch", "-notext", "-preserveDN", "-config",
                                    (ca / "ca.cnf").string(), "-in", csr.string(), "-out",
                                    (d / "cert.pem").string()};
      if (expired_set.count(name))
        a.insert(a.end(), {"-startdate", "20200101000000Z", "-enddate", "20200102000000Z"});
      else
        a.insert(a.end(), {"-days", std::to_string(days)});
      openssl(a, log);
      if (!in_guid_class(guid_first_octet(d / "cert.pem", false), vendor))
        throw RunTimeError("the certificate of '" + name + "' left its GUID class");
      write_file(d / "vendor", (vendor.empty() ? "any" : vendor) + "\n");
      std::vector<std::string> publish = role_topics().at(role);
      if (estop.count(name) && role != "estop") publish.push_back("system/estop");
      write_file(d / "permissions.xml", permissions_xml(name, cn, publish));
      smime_sign(d / "permissions.xml", d / "permissions.p7s");
      fs::copy_file(ca / "identity_ca.pem", d / "identity_ca.pem");
      fs::copy_file(ca / "permissions_ca.pem", d / "permissions_ca.pem");
      fs::copy_file(root / "governance.p7s", d / "governance.p7s");
      write_file(d / "role", role + "\n");
    }
    if (!revoked.empty()) {
      for (const auto& r : revoked)
        openssl({"ca", "-config", (ca / "ca.cnf").string(), "-revoke",
                 (root / r / "cert.pem").string()},
                log);
      openssl({"ca", "-config", (ca / "ca.cnf").string(), "-gencrl", "-out",
               (root / "identity_crl.pem").string()},
              log);
      for (const auto& [name, role] : ids)
        fs::copy_file(root / "identity_crl.pem", root / name / "identity_crl.pem");
    }
    for (const auto& [name, role] : ids)
      std::cout << "digitus-pki: " << (root / name).string() << " (role " << role
                << (expired_set.count(name) ? ", expired" : "")
                << (std::find(revoked.begin(), revoked.end(), name) != revoked.end() ? ", revoked"
                                                                                     : "")
                << ")\n";
    return 0;
  });
}
