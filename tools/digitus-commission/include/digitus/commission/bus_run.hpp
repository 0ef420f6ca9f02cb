#pragma once
// One posture of the commissioning experiment on the live stack (docs/commissioning.md): the
// commissioner is a command owner like a finger controller. It reads FingerState, answers
// every tick of its fingers with MotorCommand{tick, seq, duty} (controller_id its own), and
// watches system/gateway and system/estop. It only sends what the gateway validates like any
// controller's command; it starts recording once the gateway shows the finger ACTIVE under
// its commands (a running controller stands aside first: docs/finger-node.md "Standing
// aside"), and aborts with duty 0 on an e-stop or a SAFE transition of one of its fingers.
// With safe_retries > 0 (an operator's choice, default 0) a SAFE transition while a finger is
// recorded discards that finger's recording of the posture instead and records it again from
// the start once the gateway has it ACTIVE under our commands again, up to safe_retries times;
// one more aborts.
#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "digitus/bus/participant.hpp"
#include "digitus/commission/experiment.hpp"

namespace digitus::commission {

struct BusRunOptions {
  std::uint32_t controller_id = 0xC0;  ///< MotorCommand.controller_id of the commissioner
  double state_timeout_s = 20;     ///< no FingerState of a finger for this long: error (start-up)
  double lost_state_s = 2;         ///< during the experiment: abort
  double takeover_timeout_s = 10;  ///< the gateway does not admit us as owner: abort
  /// true: someone else may own the fingers (--join): wait to see the finger not ACTIVE (its
  /// controller standing aside) and then ACTIVE under our commands before recording.
  bool expect_takeover = false;
  /// Recording starts once the finger has been ACTIVE under our commands (duty 0) for this
  /// much stack time (ticks x ts, so a fast lockstep run does not spin through thousands of
  /// ticks): a hand whose link or deadline wobbles at start-up is not recorded.
  double settle_s = 0.5;
  /// SAFE transitions of one finger during one posture's recording that restart the recording
  /// (its samples so far are dropped: a record must be one uninterrupted experiment); the next
  /// one aborts. 0 (default): the first SAFE aborts. An e-stop always aborts.
  int safe_retries = 0;
  /// Called (from run_posture's thread) when a recording starts again: finger id, why.
  std::function<void(std::size_t, const std::string&)> on_retry;
};

struct PostureRun {
  std::map<std::size_t, ident::Dataset> logs;  ///< finger id -> t,u,y
  std::map<std::size_t, int> gaps;             ///< ticks not seen (wall mode)
  bool aborted = false;
  std::string abort_reason;         ///< "e-stop engaged by X: why" | "gateway put index SAFE" | ...
  std::uint64_t zero_commands = 0;  ///< duty-0 commands sent on the abort
  /// Recordings started again after a SAFE transition: finger id and why (in order).
  std::vector<std::pair<std::size_t, std::string>> retries;
};

/// Runs the experiment of `fingers` in one posture until every finger has its samples, an
/// abort, or `stop`. Throws RunTimeError when a finger's state never arrives.
PostureRun run_posture(bus::Participant& p, const std::vector<std::size_t>& fingers,
                       const ExperimentOptions& opt, const std::string& posture,
                       const BusRunOptions& ro, const std::atomic<bool>& stop);

}  // namespace digitus::commission
