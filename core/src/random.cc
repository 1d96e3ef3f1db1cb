#include "roboplace/core/random.h"

#include <cmath>

namespace roboplace {
namespace {

constexpr double kTwoTo32 = 4294967296.0;            // 2^32
constexpr double kTwoTo64 = 18446744073709551616.0;  // 2^64

// generate_canonical's guard: a sum that rounds up to 2^64 would give 1, outside [0, 1).
double BelowOne(double u) { return u >= 1.0 ? std::nextafter(1.0, 0.0) : u; }

// The product and the sum are separate statements so that no compiler fuses them into one
// fused multiply-add (clang's default -ffp-contract=on fuses within an expression only), which
// would round differently from libstdc++ on targets with FMA.
double Scale(double u, double lo, double hi) {
  const double scaled = u * (hi - lo);
  return scaled + lo;
}

}  // namespace

double Canonical(std::mt19937_64& rng) {
  static_assert(std::mt19937_64::min() == 0 && std::mt19937_64::max() == ~std::uint64_t{0});
  return BelowOne(static_cast<double>(rng()) / kTwoTo64);
}

double Canonical(std::mt19937& rng) {
  static_assert(std::mt19937::min() == 0 && std::mt19937::max() == 0xffffffffu);
  // Low word first: the draws are taken in this order.
  const double low = static_cast<double>(rng());
  const double high = static_cast<double>(rng());
  return BelowOne((low + high * kTwoTo32) / kTwoTo64);
}

double UniformReal(std::mt19937_64& rng, double lo, double hi) {
  return Scale(Canonical(rng), lo, hi);
}

double UniformReal(std::mt19937& rng, double lo, double hi) {
  return Scale(Canonical(rng), lo, hi);
}

double UniformSymmetric(std::mt19937& rng) {
  return 2.0 * ((static_cast<double>(rng()) + 0.5) / kTwoTo32) - 1.0;
}

std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double SplitMix64Canonical(std::uint64_t* state) {
  return static_cast<double>(SplitMix64(state) >> 11) * 0x1.0p-53;
}

double SplitMix64Uniform(std::uint64_t* state, double lo, double hi) {
  const double scaled = SplitMix64Canonical(state) * (hi - lo);
  return lo + scaled;
}

std::uint64_t CombineSeeds(std::uint32_t seed, std::uint32_t stream) {
  std::uint64_t state = (static_cast<std::uint64_t>(seed) << 32) + stream;
  return SplitMix64(&state);
}

}  // namespace roboplace
