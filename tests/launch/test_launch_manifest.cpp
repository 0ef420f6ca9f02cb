// Manifest parsing: start order, variables, and errors that name file:line and the field.
#include <algorithm>

#include <catch2/catch.hpp>

#include "digitus/common/error.hpp"
#include "digitus/launch/manifest.hpp"

using digitus::ConfigError;
using digitus::launch::parse_manifest;
using digitus::launch::RestartPolicy;

namespace {
// A shipped manifest (a path under the source tree) with the variables digitus-launch
// gives it, and `extra` (e.g. TS).
digitus::launch::Manifest load_shipped(const std::string& rel,
                                       digitus::launch::Variables extra = {}) {
  const std::string src = DIGITUS_SOURCE_DIR;
  const std::string f = src + "/" + rel;
  extra.insert({{"OUT_DIR", "out"},
                {"SOURCE_DIR", src},
                {"BUILD_DIR", DIGITUS_BINARY_DIR},
                {"MANIFEST_DIR", f.substr(0, f.rfind('/'))}});
  return digitus::launch::load_manifest(f, extra);
}

std::string error_of(const std::string& yaml) {
  try {
    parse_manifest(yaml, "m.yaml", {{"OUT_DIR", "out"}});
  } catch (const digitus::Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("manifest: dependencies start first, fields and variables are read") {
  const auto m = parse_manifest(R"(
description: demo
domain: 7
grace_s: 1.5
boards:
  hand: {dds_profile: "${OUT_DIR}/p.xml", dds: fastdds}
nodes:
  - name: ctl
    executable: digitus-finger
    args: [--finger, index, --log, "${OUT_DIR}/x.csv"]
    depends_on: [gw]
    board: hand
    restart: on-failure
    max_restarts: 5
  - name: gw
    executable: /bin/true
    restart: always
    ready_log: READY
    env: {A: "1"}
)", "m.yaml", {{"OUT_DIR", "/tmp/o"}});
  REQUIRE(m.nodes.size() == 2);
  CHECK(m.nodes[0].name == "gw");  // dependency first
  CHECK(m.nodes[1].name == "ctl");
  CHECK(m.nodes[1].args.back() == "/tmp/o/x.csv");
  CHECK(digitus::launch::expand("${TS_UNSET_X:-0.01}/${OUT_DIR:-z}", {{"OUT_DIR", "o"}}, "w") ==
        "0.01/o");
  CHECK(m.nodes[1].restart == RestartPolicy::kOnFailure);
  CHECK(m.nodes[1].max_restarts == 5);
  CHECK(m.nodes[0].restart == RestartPolicy::kAlways);
  CHECK(m.nodes[0].env.at("A") == "1");
  CHECK(m.boards.at("hand").dds_profile == "/tmp/o/p.xml");
  CHECK(m.boards.at("hand").dds == "fastdds");
  CHECK(m.domain == 7);
  CHECK(m.grace_s == 1.5);
}

TEST_CASE("manifest: a number may be a variable, expanded then read") {
  const std::string y = "ts: ${TS:-0.01}\nnodes:\n  - {name: a, executable: x}\n";
  CHECK(parse_manifest(y, "m.yaml", {}).ts == 0.01);  // the fallback
  CHECK(parse_manifest(y, "m.yaml", {{"TS", "0.001"}}).ts == 0.001);
  CHECK_THAT(
      [&] {
        try {
          parse_manifest(y, "m.yaml", {{"TS", "fast"}});
        } catch (const ConfigError& e) {
          return std::string(e.what());
        }
        return std::string();
      }(),
      Catch::Contains("m.yaml:1") && Catch::Contains("'ts' = 'fast'") &&
          Catch::Contains("a number"));
}

TEST_CASE("manifest: bad input names the line, the field and what is allowed") {
  CHECK_THAT(error_of("nodes:\n  - name: a\n    executable: x\n    restrat: never\n"),
             Catch::Contains("m.yaml:4") && Catch::Contains("unknown field 'restrat'") &&
                 Catch::Contains("allowed:"));
  CHECK_THAT(error_of("nodes:\n  - name: a\n    executable: x\n    restart: sometimes\n"),
             Catch::Contains("m.yaml:4") && Catch::Contains("never, on-failure, always"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x}\n  - {name: a, executable: y}\n"),
             Catch::Contains("m.yaml:3") && Catch::Contains("duplicate node name 'a'"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, depends_on: [b]}\n"),
             Catch::Contains("depends on 'b'"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, depends_on: [b]}\n"
                      "  - {name: b, executable: x, depends_on: [a]}\n"),
             Catch::Contains("dependency cycle") && Catch::Contains("a -> b -> a"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, board: hand}\n"),
             Catch::Contains("board 'hand'"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: \"${NOPE_NOT_SET_X}/x\"}\n"),
             Catch::Contains("unknown variable '${NOPE_NOT_SET_X}'") && Catch::Contains("OUT_DIR"));
  CHECK_THAT(error_of("domain: 300\nnodes:\n  - {name: a, executable: x}\n"),
             Catch::Contains("m.yaml:1") && Catch::Contains("0..232"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, max_restarts: -1}\n"),
             Catch::Contains("max_restarts"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, backoff_s: -1}\n"),
             Catch::Contains("backoff_s") && Catch::Contains(">= 0"));
  CHECK_THAT(error_of("nodes:\n  - {name: a}\n"), Catch::Contains("needs an 'executable'"));
  // Process-wide settings a plain program would lose at exec: refused, not dropped.
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, bus_args: false,\n"
                      "     realtime: {lock_memory: true}}\n"),
             Catch::Contains("m.yaml:3") && Catch::Contains("realtime.lock_memory needs a Digitus"));
  CHECK_THAT(error_of("nodes:\n  - {name: a, executable: x, bus_args: false,\n"
                      "     realtime: {cpu_latency_us: 0}}\n"),
             Catch::Contains("m.yaml:3") &&
                 Catch::Contains("realtime.cpu_latency_us needs a Digitus node"));
  CHECK_THAT(error_of("nodes: []\n"), Catch::Contains("non-empty 'nodes'"));
  CHECK_THAT(error_of("nodes: [\n"), Catch::Contains("not valid YAML"));
  CHECK_THAT(error_of("nodes:\n  - {name: \"a b\", executable: x}\n"), Catch::Contains("blanks"));
  CHECK_THROWS_AS(digitus::launch::load_manifest("/nonexistent/m.yaml"), digitus::FileError);
}

TEST_CASE("manifest: the shipped deploy manifests parse") {
  for (const char* f : {"hand-wall.yaml", "hand-lockstep.yaml", "two-board.yaml", "hand-emg.yaml",
                        "ability-hand-emulated.yaml"}) {
    INFO(f);
    const auto m = load_shipped(std::string("deploy/manifests/") + f);
    CHECK(m.nodes.size() >= 4);
    CHECK(m.ts == 0.01);  // ${TS:-0.01}, TS not set
  }
}

TEST_CASE("manifest: every shipped manifest runs all its clocked nodes at the run's TS") {
  // A node left at its default 10 ms in a 1 kHz run publishes windows the controllers reject
  // (hand-emg's trajectory did: every finger held at 1 kHz). The rule, per node: plant,
  // gateway, trajectory and the model design take --ts, and it is the manifest's ts.
  for (const char* f :
       {"deploy/manifests/hand-wall.yaml", "deploy/manifests/hand-emg.yaml",
        "deploy/manifests/hand-lockstep.yaml", "deploy/manifests/two-board.yaml",
        "deploy/manifests/ability-hand-emulated.yaml", "tests/security/hand-secure.yaml"}) {
    INFO(f);
    const auto m = load_shipped(f, {{"TS", "0.004"}});
    CHECK(m.ts == 0.004);
    int clocked = 0;
    for (const auto& n : m.nodes) {
      const std::string exe = n.executable.substr(n.executable.rfind('/') + 1);
      if (exe != "digitus-plant" && exe != "digitus-gateway" && exe != "digitus-trajectory" &&
          exe != "digitus-sim")
        continue;
      INFO(n.name);
      ++clocked;
      const auto it = std::find(n.args.begin(), n.args.end(), "--ts");
      REQUIRE(it != n.args.end());
      REQUIRE(it + 1 != n.args.end());
      CHECK(*(it + 1) == "0.004");
    }
    CHECK(clocked >= 3);
  }
}
