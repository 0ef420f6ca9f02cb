#pragma once
// Factories of the three backends (internal). Only fastdds_*.cpp and cyclonedds_*.cpp include
// vendor headers.
#include <memory>

#include "digitus/bus/participant.hpp"

namespace digitus::bus::detail {
std::unique_ptr<ParticipantBackend> make_fake_backend(const ParticipantConfig& config);
#ifdef DIGITUS_BUS_HAS_FASTDDS
std::unique_ptr<ParticipantBackend> make_fastdds_backend(const ParticipantConfig& config);
#endif
#ifdef DIGITUS_BUS_HAS_CYCLONEDDS
std::unique_ptr<ParticipantBackend> make_cyclonedds_backend(const ParticipantConfig& config);
#endif
}  // namespace digitus::bus::detail
