#include "digitus/gateway/ownership_tracker.hpp"

namespace digitus::gateway {

Verdict OwnershipTracker::admit(const bus::MotorCommand& c, std::uint64_t writer,
                                bool owner_live) noexcept {
  bool restart_seq = !has_owner_;
  if (has_owner_ && c.controller_id != owner_) {
    if (owner_live) return Verdict::kWrongOwner;
    restart_seq = true;  // a new controller takes over a finger whose owner is not live
  } else if (has_owner_ && c.seq <= last_seq_) {
    if (owner_live) return Verdict::kOutOfSequence;
    restart_seq = true;  // the same id counting from 1 again: a restarted controller
  }
  // The tick rule holds for every writer, new or restarted: one admitted command per tick.
  if (has_tick_ && c.tick <= last_tick_) return Verdict::kStale;
  if (has_owner_ && (c.controller_id != owner_ || restart_seq)) ++takeovers_;
  has_owner_ = true;
  owner_ = c.controller_id;
  writer_ = writer;
  last_seq_ = c.seq;
  has_tick_ = true;
  last_tick_ = c.tick;
  return Verdict::kAccepted;
}

}  // namespace digitus::gateway
