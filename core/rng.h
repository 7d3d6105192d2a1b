#pragma once
/// Deterministic seeding. RNGs are passed explicitly (never global); every consumer derives its
/// own stream from (seed, stream id) so adding a consumer does not shift the others' numbers.
#include <cmath>
#include <cstdint>
#include <random>

namespace exo {

using Rng = std::mt19937_64;

/// SplitMix64 finaliser: a good 64-bit mix, so nearby (seed, stream) pairs give unrelated states.
constexpr std::uint64_t splitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// The RNG for stream `stream` of run seed `seed`.
inline Rng makeRng(std::uint64_t seed, std::uint64_t stream = 0) {
  return Rng{splitMix64(splitMix64(seed) ^ splitMix64(stream + 0x632BE59BD9B4E019ull))};
}

/// Standard normal sample; std::normal_distribution's output is implementation-defined, this
/// one (Box-Muller on 53-bit uniforms) is the same on every platform.
inline double sampleNormal(Rng& rng) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * 0x1.0p-53;  // (0, 1]
  const double u2 = static_cast<double>(rng() >> 11) * 0x1.0p-53;          // [0, 1)
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
}

/// Uniform sample in [lo, hi).
inline double sampleUniform(Rng& rng, double lo, double hi) {
  return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
}

}  // namespace exo
