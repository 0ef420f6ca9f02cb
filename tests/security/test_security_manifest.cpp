// The manifest's `security:` block (docs/security.md): parsed, validated, and turned into
// each bus node's --security flag by the launcher.
#include <catch2/catch.hpp>

#include <algorithm>
#include <string>

#include "digitus/common/error.hpp"
#include "digitus/launch/manifest.hpp"
#include "digitus/launch/supervisor.hpp"

using digitus::launch::parse_manifest;

namespace {
const char* kNodes = R"(
nodes:
  - name: gateway
    executable: digitus-gateway
  - name: model
    executable: digitus-sim
    bus_args: false
)";
std::string with(const std::string& security) { return security + kNodes; }
}  // namespace

TEST_CASE("security manifest: the block turns it on, each bus node gets its own directory") {
  const auto m = parse_manifest(with("security:\n  dir: \"${OUT_DIR}/pki\"\n"
                                     "  estop_writers: [button]\n"),
                                "m.yaml", {{"OUT_DIR", "out"}});
  CHECK(m.security.enabled);
  CHECK(m.security.dir == "out/pki");
  REQUIRE(m.security.estop_writers.size() == 1);
  CHECK(m.security.estop_writers[0] == "button");
  digitus::launch::Supervisor sup(m, {});
  for (const auto& n : m.nodes) {
    const auto argv = sup.command_line(n);
    const auto it = std::find(argv.begin(), argv.end(), "--security");
    if (n.name == "gateway") {
      REQUIRE(it != argv.end());
      REQUIRE(it + 1 != argv.end());
      CHECK(*(it + 1) == "out/pki/gateway");
    } else {
      CHECK(it == argv.end());  // not a bus node: no bus flags at all
    }
  }
}

TEST_CASE("security manifest: off, or no block, passes no --security") {
  for (const std::string& head : {std::string("security:\n  enabled: \"${SECURITY:-off}\"\n"
                                              "  dir: out/pki\n"),
                                  std::string()}) {
    const auto m = parse_manifest(with(head), "m.yaml", {});
    CHECK_FALSE(m.security.enabled);
    digitus::launch::Supervisor sup(m, {});
    const auto argv = sup.command_line(m.nodes.front());
    CHECK(std::find(argv.begin(), argv.end(), "--security") == argv.end());
  }
}

TEST_CASE("security manifest: bad values name the field and what is allowed") {
  using Catch::Matchers::Contains;
  CHECK_THROWS_WITH(parse_manifest(with("security:\n  enabled: maybe\n  dir: d\n"), "m.yaml"),
                    Contains("m.yaml:2") && Contains("allowed: on, off, true, false"));
  CHECK_THROWS_WITH(parse_manifest(with("security:\n  estop_writers: [a]\n"), "m.yaml"),
                    Contains("needs 'dir'"));
  CHECK_THROWS_WITH(parse_manifest(with("security:\n  dir: d\n  keys: x\n"), "m.yaml"),
                    Contains("unknown field 'keys'"));
}
