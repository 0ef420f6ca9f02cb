#pragma once
// The hand side of a manifest (the simulated plant or the hand's backend, and the gateway),
// started and supervised by digitus-launch's Supervisor on a thread of its own while the
// commissioner drives the fingers (docs/commissioning.md). No second launcher: the processes
// are started, logged, restarted and stopped exactly as digitus-launch does it.
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "digitus/launch/manifest.hpp"
#include "digitus/launch/supervisor.hpp"

namespace digitus::commission {

/// The executables that make the hand side (a node whose executable's file name is one of
/// these is kept; the controllers, trajectory, intent and model steps are not).
bool is_hand_side(const launch::NodeSpec& n);
/// The manifest reduced to its hand side; dependencies on the removed nodes are dropped.
/// ConfigError when nothing is left (the manifest has no plant, hand backend or gateway).
launch::Manifest hand_side(launch::Manifest m);

/// Runs a manifest's Supervisor on its own thread until stop() (or every node ended).
class HandSide {
 public:
  HandSide(launch::Manifest m, launch::SupervisorOptions so);
  ~HandSide();  ///< stop()
  HandSide(const HandSide&) = delete;
  HandSide& operator=(const HandSide&) = delete;
  /// Stops every process (SIGTERM, then SIGKILL after the grace) and waits; returns the
  /// Supervisor's exit code (0: no node failed for good).
  int stop();
  [[nodiscard]] bool ended() const { return ended_.load(); }
  [[nodiscard]] std::string node_names() const;

 private:
  std::unique_ptr<launch::Supervisor> sup_;
  std::atomic<bool> stop_{false}, ended_{false};
  int rc_ = 0;
  std::thread thread_;
};

}  // namespace digitus::commission
