#pragma once
// Content hashes for cache keys and file checksums (not cryptographic).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace xg {

// 64-bit FNV-1a over bytes (or text); `seed` chains several calls. Distinct names, so a string
// literal never binds to the (pointer, size) form.
inline uint64_t fnv1a64_bytes(const void* data, size_t size,
                              uint64_t seed = 0xcbf29ce484222325ULL) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  uint64_t h = seed;
  for (size_t i = 0; i < size; ++i) {
    h ^= bytes[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}
inline uint64_t fnv1a64(std::string_view text, uint64_t seed = 0xcbf29ce484222325ULL) {
  return fnv1a64_bytes(text.data(), text.size(), seed);
}

}  // namespace xg
