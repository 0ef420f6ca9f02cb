#pragma once
// The gateway's vocabulary, shared by its three pure parts (CommandValidator,
// OwnershipTracker, FingerFsm) and GatewayCore, which composes them. docs/gateway.md.
#include <cstdint>
#include <string>

#include "digitus/bus/messages.hpp"

namespace digitus::gateway {

inline constexpr std::size_t kFingers = bus::kFingerCount;

enum class ClockMode : std::uint8_t { kWall, kLockstep };
/// "wall" | "lockstep"; throws ConfigError listing both.
ClockMode parse_clock_mode(const std::string& s);
const char* to_string(ClockMode m);

/// Per-finger mode, as published in GatewayStatus::mode.
enum class FingerMode : std::uint8_t {
  kOff = 0,     ///< not active, or no command yet (duty 0)
  kActive = 1,  ///< validated commands are forwarded
  kSafe = 2     ///< duty 0 until `recover_count` valid commands for consecutive ticks
};
const char* to_string(FingerMode m);

/// Why a finger went SAFE (last cause), for logs and status text.
enum class SafeCause : std::uint8_t { kNone, kDeadline, kLiveliness, kEmergencyStop, kPlantLost };
const char* to_string(SafeCause c);

/// Verdict on one MotorCommand. Everything but kAccepted* is a rejection: counted, never
/// forwarded.
enum class [[nodiscard]] Verdict : std::uint8_t {
  kAccepted,        ///< forwarded (possibly clamped / rate-limited / joint-guarded)
  kAcceptedSafe,    ///< valid, counts towards recovery, but the finger stays SAFE (duty 0)
  kUnknownFinger,   ///< finger id >= 6 or finger not active in this gateway
  kNotFinite,       ///< NaN or infinite duty
  kOutOfRange,      ///< |duty| > 100
  kStale,           ///< tick older than allowed (k, or k-1 in wall mode), or not newer than
                    ///< the last accepted tick of this plant session (a duplicate)
  kFuture,          ///< tick ahead of the plant's tick
  kOutOfSequence,   ///< seq not strictly increasing for this finger and its live owner
  kWrongOwner,      ///< controller_id differs from the live owner of the finger
  kNoState,         ///< no encoder sample yet: nothing to validate the tick against
  kCount
};
inline constexpr std::size_t kVerdictCount = static_cast<std::size_t>(Verdict::kCount);
static_assert(kVerdictCount == bus::kGatewayVerdicts, "GatewayStatus::verdicts follows Verdict");
const char* to_string(Verdict v);
inline bool accepted(Verdict v) { return v == Verdict::kAccepted || v == Verdict::kAcceptedSafe; }

}  // namespace digitus::gateway
