#pragma once
// FNV-1a, 64 bit (Fowler, Noll, Vo; offset basis 14695981039346656037, prime 1099511628211):
// a cheap, stable fold of bytes to 64 bits. Used for a model file's identity in
// NodeStatus.model_hash and for a Fast DDS writer's 16-byte GUID as the bus's writer id.
#include <cstdint>
#include <string_view>

namespace digitus {

constexpr std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 14695981039346656037ULL;  // offset basis
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;  // prime
  }
  return h;
}

}  // namespace digitus
