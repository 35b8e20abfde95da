#pragma once
// Platform-independent random draws for object generation. std::mt19937_64 is fully specified
// by the standard, but the std distributions are not, so every draw goes through these helpers,
// which use only the raw 64-bit output and integer/IEEE arithmetic: the same seed gives the same
// objects on every platform and standard library.
#include <cstdint>
#include <random>

namespace xg {

// A double in [a, b): a + (b - a) * u with u = the top 53 bits of one draw / 2^53.
inline double uniform(std::mt19937_64& rng, double a, double b) {
  const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return a + (b - a) * u;
}

// An integer in [lo, hi] (inclusive), unbiased (rejection on the raw 64-bit output).
inline int64_t uniform_int(std::mt19937_64& rng, int64_t lo, int64_t hi) {
  const uint64_t span = static_cast<uint64_t>(hi - lo) + 1;  // 0 means the full 2^64 range
  if (span == 0) return static_cast<int64_t>(rng());
  const uint64_t limit = UINT64_MAX - UINT64_MAX % span;  // accept draws below limit
  uint64_t x = rng();
  while (x >= limit) x = rng();
  return lo + static_cast<int64_t>(x % span);
}

// SplitMix64 finaliser: a bijection on 64-bit integers that scrambles nearby seeds, so seeds
// 0, 1, 2 ... start unrelated generator streams.
inline uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

}  // namespace xg
