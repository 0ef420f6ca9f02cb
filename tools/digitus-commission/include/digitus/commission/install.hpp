#pragma once
// Installing a commissioned model on a running finger controller over the bus
// (digitus-commission --install, docs/commissioning.md): a system/model request to the
// controller's node, answered in its NodeStatus (docs/finger-node.md "Reload on a bus command").
#include <atomic>
#include <cstdint>
#include <string>

#include "digitus/bus/participant.hpp"

namespace digitus::commission {

struct InstallRequest {
  std::string model_path;           ///< absolute path of the model file
  std::string node;                 ///< target node (NodeStatus key); "" = by controller_id
  std::uint32_t controller_id = 1;  ///< target controller id when node is ""
  std::uint64_t request_id = 0;     ///< non-zero, echoed in NodeStatus.command_request_id
  double timeout_s = 10;            ///< no answer (or the new model not running) by then: failed
};

struct InstallResult {
  bool answered = false;   ///< a NodeStatus answered request_id
  bool accepted = false;   ///< ... with "accepted"
  bool running = false;    ///< ... and its model_hash is the file's
  std::string node;        ///< the node that answered
  std::string reason;      ///< its command_reason (the refusal), or what went wrong here
  std::uint64_t hash = 0;  ///< the file's FNV-1a
  double seconds = 0;      ///< from the first request to the outcome
};

/// Sends the request (again every 0.5 s until answered: the node answers a request id once,
/// so a repeat is harmless) and waits for the answer, and for an accepted one until the node's
/// NodeStatus reports the file's hash (the model is swapped in at the node's next step).
InstallResult install_model(bus::Participant& p, const InstallRequest& r,
                            const std::atomic<bool>& stop);

}  // namespace digitus::commission
