#include "sim/random_stream.hpp"

#include <cmath>

#include "sim/units.hpp"

namespace uavform {
namespace {

std::uint64_t Mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t Fnv1a64(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

RandomStream::RandomStream(std::uint64_t seed, long index, std::string_view key)
    : state_(Mix(Mix(seed + 0x9e3779b97f4a7c15ULL) ^ (static_cast<std::uint64_t>(index) * 0xd1b54a32d192ed03ULL)) ^
             Fnv1a64(key)) {}

std::uint64_t RandomStream::NextBits() {
  state_ += 0x9e3779b97f4a7c15ULL;  // SplitMix64
  return Mix(state_);
}

double RandomStream::Uniform01() { return static_cast<double>(NextBits() >> 11) * 0x1.0p-53; }

double RandomStream::Normal() {
  // Box-Muller with u1 in (0, 1]: the same two draws give the same number everywhere.
  const double u1 = 1.0 - Uniform01(), u2 = Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

}  // namespace uavform
