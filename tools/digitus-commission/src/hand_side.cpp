#include "digitus/commission/hand_side.hpp"

#include <algorithm>
#include <filesystem>

#include "digitus/common/error.hpp"

namespace digitus::commission {

bool is_hand_side(const launch::NodeSpec& n) {
  const std::string exe = std::filesystem::path(n.executable).filename().string();
  return exe == "digitus-plant" || exe == "digitus-gateway" || exe == "digitus-hand-emulator";
}

launch::Manifest hand_side(launch::Manifest m) {
  std::vector<launch::NodeSpec> kept;
  for (auto& n : m.nodes)
    if (is_hand_side(n)) kept.push_back(n);
  if (kept.empty())
    throw ConfigError(m.path +
                      ": no hand side to start (no node runs digitus-plant, digitus-gateway or "
                      "digitus-hand-emulator); use --join with a running stack");
  for (auto& n : kept) {
    auto& d = n.depends_on;
    d.erase(std::remove_if(d.begin(), d.end(),
                           [&](const std::string& dep) {
                             return std::none_of(kept.begin(), kept.end(),
                                                 [&](const auto& k) { return k.name == dep; });
                           }),
            d.end());
    n.ends_run = false;  // the commissioner ends the run when its experiment is done
  }
  m.nodes = std::move(kept);
  m.duration_s = 0;
  return m;
}

HandSide::HandSide(launch::Manifest m, launch::SupervisorOptions so)
    : sup_(std::make_unique<launch::Supervisor>(std::move(m), std::move(so))) {
  thread_ = std::thread([this] {
    rc_ = sup_->run(stop_);
    ended_.store(true);
  });
}

HandSide::~HandSide() { (void)stop(); }

int HandSide::stop() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
  return rc_;
}

std::string HandSide::node_names() const {
  std::string s;
  for (const auto& n : sup_->manifest().nodes) s += (s.empty() ? "" : ", ") + n.name;
  return s;
}

}  // namespace digitus::commission
