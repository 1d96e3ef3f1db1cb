// The project's distributions: libstdc++'s uniform doubles to the bit, and sequences pinned by
// known values so that they hold on every standard library.
#include "roboplace/core/random.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>
#include <set>

namespace roboplace {
namespace {

// Ranges that cover a symmetric, an offset, a tiny and a wide interval, and an empty one.
constexpr std::array<std::array<double, 2>, 6> kRanges = {{{-1.0, 1.0},
                                                           {0.0, 1.0},
                                                           {-3.141592653589793, 3.141592653589793},
                                                           {0.25, 0.2500001},
                                                           {-20.0, 1e6},
                                                           {2.0, 2.0}}};

#if defined(__GLIBCXX__)
TEST(UniformReal, EqualsLibstdcxxUniformRealDistributionOnMt19937_64) {
  for (const std::uint64_t seed : {0ULL, 1ULL, 42ULL, 20240601ULL, 0xffffffffffffffffULL}) {
    std::mt19937_64 ours(seed), theirs(seed);
    for (int i = 0; i < 20000; ++i) {
      const auto& [lo, hi] = kRanges[i % kRanges.size()];
      const double expected = std::uniform_real_distribution<double>(lo, hi)(theirs);
      ASSERT_EQ(UniformReal(ours, lo, hi), expected) << "seed " << seed << ", draw " << i;
    }
    EXPECT_EQ(ours, theirs) << "seed " << seed << ": the engines advanced differently";
  }
}

TEST(UniformReal, EqualsLibstdcxxUniformRealDistributionOnMt19937) {
  for (const std::uint32_t seed : {0u, 1u, 42u, 20140901u, 0xffffffffu}) {
    std::mt19937 ours(seed), theirs(seed);
    for (int i = 0; i < 20000; ++i) {
      const auto& [lo, hi] = kRanges[i % kRanges.size()];
      const double expected = std::uniform_real_distribution<double>(lo, hi)(theirs);
      ASSERT_EQ(UniformReal(ours, lo, hi), expected) << "seed " << seed << ", draw " << i;
    }
    EXPECT_EQ(ours, theirs) << "seed " << seed << ": the engines advanced differently";
  }
}

TEST(Canonical, EqualsLibstdcxxGenerateCanonical) {
  std::mt19937_64 ours64(7), theirs64(7);
  std::mt19937 ours32(7), theirs32(7);
  for (int i = 0; i < 20000; ++i) {
    ASSERT_EQ(Canonical(ours64), (std::generate_canonical<double, 53>(theirs64))) << i;
    ASSERT_EQ(Canonical(ours32), (std::generate_canonical<double, 53>(theirs32))) << i;
  }
}
#endif

// Computed once; on a standard library whose distributions differ these still hold.
TEST(UniformReal, GivesItsKnownValuesOnMt19937_64) {
  std::mt19937_64 rng(42);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), 0x1.43f59e784cb1ap+0);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), 0x1.d58d5e5a56dep-1);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), 0x1.41a5c37d2b1b6p+0);
}

TEST(UniformReal, GivesItsKnownValuesOnMt19937) {
  std::mt19937 rng(42);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), 0x1.63beb91a1fa5ap+0);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), -0x1.cc7d034c9767cp-2);
  EXPECT_EQ(UniformReal(rng, -1.0, 2.0), 0x1.56cd7cd7322bep+0);
}

TEST(UniformReal, TakesOneDrawOfMt19937_64AndTwoOfMt19937) {
  std::mt19937_64 rng64(3), reference64(3);
  UniformReal(rng64, 0.0, 1.0);
  reference64.discard(1);
  EXPECT_EQ(rng64, reference64);
  std::mt19937 rng32(3), reference32(3);
  UniformReal(rng32, 0.0, 1.0);
  reference32.discard(2);
  EXPECT_EQ(rng32, reference32);
}

TEST(UniformReal, StaysInsideItsHalfOpenRange) {
  std::mt19937_64 rng64(11);
  std::mt19937 rng32(11);
  for (int i = 0; i < 100000; ++i) {
    const double a = UniformReal(rng64, -0.5, 0.5), b = UniformReal(rng32, -0.5, 0.5);
    ASSERT_GE(a, -0.5);
    ASSERT_LT(a, 0.5);
    ASSERT_GE(b, -0.5);
    ASSERT_LT(b, 0.5);
  }
}

TEST(UniformSymmetric, GivesItsKnownValuesInsideMinusOneToOne) {
  std::mt19937 rng(42);
  EXPECT_EQ(UniformSymmetric(rng), -0x1.00f11cccp-2);
  EXPECT_EQ(UniformSymmetric(rng), 0x1.2fa8f6cep-1);
  EXPECT_EQ(UniformSymmetric(rng), 0x1.cd880d72p-1);
  for (int i = 0; i < 100000; ++i) {
    const double u = UniformSymmetric(rng);
    ASSERT_GT(u, -1.0);
    ASSERT_LT(u, 1.0);
  }
}

TEST(SplitMix64, GivesTheReferenceSequenceFromZero) {
  // The first outputs of the reference implementation (Vigna's splitmix64.c) seeded 0.
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64(&state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(SplitMix64(&state), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(SplitMix64(&state), 0x06c45d188009454fULL);
  EXPECT_EQ(state, 3 * 0x9e3779b97f4a7c15ULL);
}

TEST(SplitMix64Uniform, GivesItsKnownValuesFromTheTop53Bits) {
  std::uint64_t state = 0;
  EXPECT_EQ(SplitMix64Uniform(&state, -1.0, 2.0), 0x1.a661f8ac71596p+0);
  EXPECT_EQ(SplitMix64Uniform(&state, -1.0, 2.0), 0x1.2da76cff94b08p-2);
  state = 0;
  EXPECT_EQ(SplitMix64Canonical(&state), static_cast<double>(0xe220a8397b1dcdafULL >> 11) / 0x1p53);
  EXPECT_EQ(SplitMix64Canonical(&state), static_cast<double>(0x6e789e6aa1b965f4ULL >> 11) / 0x1p53);
}

TEST(CombineSeeds, IsOneSplitMix64StepFromTheSeedAboveTheStream) {
  EXPECT_EQ(CombineSeeds(1, 0), 0xc42c5a1aa3820138ULL);
  EXPECT_EQ(CombineSeeds(1, 1), 0x204391a6fd59956fULL);
  std::uint64_t state = (std::uint64_t{7} << 32) + 5;
  EXPECT_EQ(CombineSeeds(7, 5), SplitMix64(&state));
  std::set<std::uint64_t> seeds;
  for (std::uint32_t seed = 0; seed < 16; ++seed) {
    for (std::uint32_t stream = 0; stream < 16; ++stream) seeds.insert(CombineSeeds(seed, stream));
  }
  EXPECT_EQ(seeds.size(), 256u);
}

}  // namespace
}  // namespace roboplace
