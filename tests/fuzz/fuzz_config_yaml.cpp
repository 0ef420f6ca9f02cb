// Fuzz target: the YAML configuration loaders. Every input goes to each of them (they refuse
// unknown keys, so a file of one kind fails fast in the others, and the seeds stay real
// files): the gateway (load_gateway_config), the plant node (load_plant_config), the finger
// node (finger_config_from_yaml), the simulated hand (parse_hand_params) and the grasp
// library (GraspLibrary::from_yaml). Bad input must be refused with digitus::Error; an
// accepted config must validate and read back from its own --print-config YAML unchanged.
#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "digitus/common/error.hpp"
#include "digitus/finger/finger_node.hpp"
#include "digitus/gateway/gateway_core.hpp"
#include "digitus/gateway/gateway_node.hpp"
#include "digitus/plant/plant_node.hpp"
#include "digitus/plant_sim/params.hpp"
#include "digitus/trajectory/grasp_library.hpp"
#include "fuzz_support.hpp"

namespace {
using namespace digitus;

fuzz::MemFile& file() {
  static fuzz::MemFile f;
  return f;
}
const std::string& put(const std::string& text) {
  return file().write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

/// Runs `f`; true when it returned, false when it refused the input with digitus::Error.
/// Any other exception escapes: libFuzzer reports it as a finding.
template <class F>
bool accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const digitus::Error&) {
    return false;
  }
}

void gateway_config(const std::string& text) {
  gateway::GatewayConfig c;
  gateway::GatewayNodeOptions o;
  if (!accepts([&] {
        gateway::load_gateway_config(put(text), c, o);
        c.validate();
      }))
    return;
  const std::string yaml = gateway::to_yaml(c, o);
  gateway::GatewayConfig c2;
  gateway::GatewayNodeOptions o2;
  if (!accepts([&] { gateway::load_gateway_config(put(yaml), c2, o2); }))
    fuzz::fail("gateway: an accepted config does not read back from to_yaml");
  DIGITUS_FUZZ_CHECK(gateway::to_yaml(c2, o2) == yaml);
}

void plant_config(const std::string& text) {
  plant::PlantConfig c;
  if (!accepts([&] {
        c = plant::load_plant_config(put(text));
        c.validate();
      }))
    return;
  const std::string yaml = plant::to_yaml(c);
  plant::PlantConfig c2;
  if (!accepts([&] { c2 = plant::load_plant_config(put(yaml)); }))
    fuzz::fail("plant: an accepted config does not read back from to_yaml");
  DIGITUS_FUZZ_CHECK(plant::to_yaml(c2) == yaml);
}

void finger_config(const std::string& text) {
  finger::FingerNodeConfig c;
  if (!accepts([&] {
        c = finger::finger_config_from_yaml(put(text));
        c.validate();
      }))
    return;
  const std::string yaml = finger::to_yaml(c);
  finger::FingerNodeConfig c2;
  if (!accepts([&] { c2 = finger::finger_config_from_yaml(put(yaml)); }))
    fuzz::fail("finger: an accepted config does not read back from to_yaml");
  DIGITUS_FUZZ_CHECK(finger::to_yaml(c2) == yaml);
}

void hand_params(const std::string& text) {
  plant_sim::HandParams p;
  if (!accepts([&] { p = plant_sim::parse_hand_params(text, "fuzz.yaml"); })) return;
  const std::string yaml = plant_sim::to_yaml(p);
  plant_sim::HandParams p2;
  if (!accepts([&] { p2 = plant_sim::parse_hand_params(yaml, "to_yaml"); }))
    fuzz::fail("hand: accepted parameters do not read back from to_yaml");
  DIGITUS_FUZZ_CHECK(plant_sim::to_yaml(p2) == yaml);
}

void grasp_library(const std::string& text) {
  (void)accepts([&] { (void)trajectory::GraspLibrary::from_yaml(text, "fuzz.yaml"); });
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  gateway_config(text);
  plant_config(text);
  finger_config(text);
  hand_params(text);
  grasp_library(text);
  return 0;
}
