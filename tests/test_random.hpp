#pragma once
// Deterministic uniform numbers for tests, the same on every platform: splitmix64, advanced
// through `state`, giving a double in [0, 1) from its top 53 bits.
#include <cstdint>

namespace granwave::test {

inline double splitmix_unit(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

}  // namespace granwave::test
