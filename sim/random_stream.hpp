#pragma once
/// @file random_stream.hpp
/// The one random-number generator of uavform: a SplitMix64 counter stream
/// with its own normal transform, so that the same seed gives the same
/// numbers on every machine and C++ library (the standard fixes no
/// algorithm for std::normal_distribution). Studies draw their variants
/// from it (study/variants.hpp), the atmosphere its turbulence
/// (sim/atmosphere.hpp).

#include <cstdint>
#include <string_view>

namespace uavform {

/// The k-th draw of stream (seed, index, key) is a pure function of the four.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, long index, std::string_view key);
  std::uint64_t NextBits();
  double Uniform01();  ///< in [0, 1), 53 bits
  double Normal();     ///< standard normal: Box-Muller, cos branch, u1 in (0, 1]

 private:
  std::uint64_t state_;
};

/// FNV-1a 64-bit hash of text.
std::uint64_t Fnv1a64(std::string_view text);

}  // namespace uavform
