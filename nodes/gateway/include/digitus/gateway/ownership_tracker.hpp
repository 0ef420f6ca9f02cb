#pragma once
// Part 2 of 3 of the gateway: who may command one finger, and is this command new? One
// tracker per finger. Pure: the caller says whether the finger's owner is live (ACTIVE).
#include <cstdint>

#include "digitus/gateway/safety_types.hpp"

namespace digitus::gateway {

class OwnershipTracker {
 public:
  /// Admits a command that passed the CommandValidator, or rejects it:
  /// - the first writer of the finger owns it; another controller_id is kWrongOwner while the
  ///   owner is live, and takes over when it is not (owner_live false: SAFE or OFF);
  /// - the owner's seq strictly increases (kOutOfSequence); while not live a lower seq from
  ///   the same id is a restarted controller: its sequence starts again;
  /// - whoever writes, a command's tick is newer than the last admitted tick of this plant
  ///   session (kStale otherwise): a copy of an admitted command is never admitted again.
  /// `writer` is the DDS writer it came from (SampleInfo::writer), recorded with the owner.
  /// Returns kAccepted or the rejection; the state changes only on kAccepted.
  [[nodiscard]] Verdict admit(const bus::MotorCommand& c, std::uint64_t writer,
                              bool owner_live) noexcept;
  /// A new plant session: its ticks count from 0 again; owner and sequence stay.
  void new_epoch() noexcept { has_tick_ = false; }

  [[nodiscard]] bool has_owner() const { return has_owner_; }
  [[nodiscard]] std::uint32_t owner() const { return owner_; }
  /// The owner's DDS writer (0 unknown): a liveliness loss of this writer is the owner's.
  [[nodiscard]] std::uint64_t owner_writer() const { return writer_; }
  [[nodiscard]] bool has_tick() const { return has_tick_; }
  [[nodiscard]] std::uint64_t last_tick() const { return last_tick_; }
  [[nodiscard]] std::uint64_t last_seq() const { return last_seq_; }
  [[nodiscard]] std::uint64_t takeovers() const { return takeovers_; }

 private:
  bool has_owner_ = false;
  std::uint32_t owner_ = 0;
  std::uint64_t writer_ = 0;
  std::uint64_t last_seq_ = 0;
  bool has_tick_ = false;
  std::uint64_t last_tick_ = 0;
  std::uint64_t takeovers_ = 0;
};

}  // namespace digitus::gateway
