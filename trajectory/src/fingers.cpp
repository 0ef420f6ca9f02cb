#include "digitus/trajectory/fingers.hpp"

namespace digitus::trajectory {

std::optional<std::size_t> finger_index(std::string_view name) noexcept {
  for (std::size_t i = 0; i < kFingerCount; ++i) {
    if (kFingerNames[i] == name) {
      return i;
    }
  }
  return std::nullopt;
}

const char* finger_name_list() noexcept {
  return "thumb, index, middle, ring, little, thumb_abduction";
}

}  // namespace digitus::trajectory
