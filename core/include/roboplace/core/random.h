// Random numbers that are the same on every platform. The engines are the standard's
// std::mt19937 and std::mt19937_64, whose output the standard fixes to the bit; the standard
// distributions are not (libstdc++ and libc++ compute std::uniform_real_distribution
// differently), so the project draws its doubles with the functions here instead.
//
// UniformReal reproduces libstdc++'s std::uniform_real_distribution<double> bit for bit on both
// engines, so every sequence drawn with it matches the one libstdc++ gives, on any standard
// library. SplitMix64 is the small counter-based generator used where a seed is derived from
// (seed, index) or a stream needs no engine state beyond one integer.
//
//   std::mt19937_64 rng(CombineSeeds(seed, start));
//   const double x = UniformReal(rng, b.x_min, b.x_max);
//
// Every function is deterministic and allocation-free; the engines advance as documented.
#pragma once

#include <cstdint>
#include <random>

namespace roboplace {

/// Uniform in [0, 1) from one draw of rng: double(x) / 2^64, with a result that rounds up to 1
/// replaced by the largest double below 1 (libstdc++'s generate_canonical<double, 53>).
double Canonical(std::mt19937_64& rng);

/// Uniform in [0, 1) from two draws x1, x2 of rng: (double(x1) + double(x2) * 2^32) / 2^64,
/// with a result that rounds up to 1 replaced by the largest double below 1 (libstdc++'s
/// generate_canonical<double, 53>).
double Canonical(std::mt19937& rng);

/// Uniform in [lo, hi): Canonical(rng) * (hi - lo) + lo, one draw. Equal, bit for bit, to
/// libstdc++'s std::uniform_real_distribution<double>(lo, hi)(rng).
double UniformReal(std::mt19937_64& rng, double lo, double hi);

/// Uniform in [lo, hi): Canonical(rng) * (hi - lo) + lo, two draws. Equal, bit for bit, to
/// libstdc++'s std::uniform_real_distribution<double>(lo, hi)(rng).
double UniformReal(std::mt19937& rng, double lo, double hi);

/// Uniform in (-1, 1) from one 32-bit draw x: 2 (x + 1/2) / 2^32 - 1, symmetric about 0.
double UniformSymmetric(std::mt19937& rng);

/// One splitmix64 step (Steele, Lea and Flood, 2014): adds 0x9e3779b97f4a7c15 to *state and
/// returns the mixed 64 bits. A bijection of the new state, so distinct states give distinct
/// outputs.
std::uint64_t SplitMix64(std::uint64_t* state);

/// Uniform in [0, 1) from the top 53 bits of one SplitMix64 step: k * 2^-53.
double SplitMix64Canonical(std::uint64_t* state);

/// Uniform in [lo, hi): lo + SplitMix64Canonical(state) * (hi - lo), one step.
double SplitMix64Uniform(std::uint64_t* state, double lo, double hi);

/// The seed of stream `stream` of a run seeded `seed` (a start, a robot): one SplitMix64 step
/// from (seed << 32) + stream, so every (seed, stream) pair gets its own, decorrelated 64 bits.
std::uint64_t CombineSeeds(std::uint32_t seed, std::uint32_t stream);

}  // namespace roboplace
