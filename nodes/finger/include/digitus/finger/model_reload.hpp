#pragma once
// The model a finger node runs and its reload (docs/finger-node.md "Model reload"): read a
// model file, check it is one a controller may run, and describe it for NodeStatus. Design
// time only (allocates, throws): the node calls it off the control thread and hands the
// designed controllers over at a step boundary.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "digitus/bus/messages.hpp"
#include "digitus/common/hash.hpp"
#include "digitus/controller/carima.hpp"

namespace digitus::finger {

/// The model's identity in NodeStatus.model_hash: digitus::fnv1a64 of the file's bytes.
using digitus::fnv1a64;

/// What NodeStatus reports about a model (fixed size: copied on the control thread).
struct ModelInfo {
  std::uint64_t hash = 0;
  std::array<char, 32> date{};    ///< source.commissioned.date, else the file's mtime (UTC)
  std::array<char, 16> method{};  ///< source.method
  double fit_val = std::numeric_limits<double>::quiet_NaN();
  double fit_val_position = std::numeric_limits<double>::quiet_NaN();
};

/// Why a controller may not run `m` at sample time `ts` ("" = it may): another sample time,
/// or a pole on or outside the unit circle beyond the finger's one integrator (the increments'
/// A of an integrating model must be stable; a position model may have one pole at z = 1).
std::string model_refusal(const controller::CarimaModel& m, double ts);

struct LoadedModel {
  controller::CarimaModel model;
  ModelInfo info;
};
/// Reads, parses and checks a model file (FileError, ModelError naming the file and why).
LoadedModel load_checked_model(const std::string& path, double ts);
/// The info of a model given without its file (hash of its JSON text).
ModelInfo describe_model(const controller::CarimaModel& m, std::uint64_t hash);

/// Whether a system/model request (docs/finger-node.md "Reload on a bus command") is for the
/// node `node_name` (its NodeStatus key) whose commands carry `controller_id`: by name, or, with
/// the name empty, by a non-zero controller id. A request for another node is not ours to
/// answer (no refusal: that node answers).
bool addressed_to(const bus::ModelCommand& c, std::string_view node_name,
                  std::uint32_t controller_id) noexcept;
/// Why a request addressed to this node is refused before its file is read ("" = it is not):
/// a controller_id that is not this node's, no path, a relative path (the node's working
/// directory is not the sender's), a path that does not exist or is not a regular file. The
/// file itself is then checked as a changed model file is (load_checked_model).
std::string model_request_refusal(const bus::ModelCommand& c, std::uint32_t controller_id);

}  // namespace digitus::finger
