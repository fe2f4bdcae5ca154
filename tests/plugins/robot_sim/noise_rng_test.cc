// NoiseRng must be std::mt19937_64 and std::normal_distribution<float> to the bit:
// the colour frames (and every frame after them) keep their pixels.
#include "noise_rng.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace checkout::robot_sim {
namespace {

TEST(NoiseRngTest, SameSequenceAsMt19937_64) {
  for (uint64_t seed : {0ull, 1ull, 7ull, 0xD1B54A32D192ED03ull}) {
    std::mt19937_64 ref(seed);
    NoiseRng rng(seed);
    for (int i = 0; i < 5000; ++i) ASSERT_EQ(rng(), ref()) << "seed " << seed << " draw " << i;
    ref.seed(seed + 3);
    rng.seed(seed + 3);
    for (int i = 0; i < 1000; ++i) ASSERT_EQ(rng(), ref()) << "reseeded, draw " << i;
  }
}

// The bulk normals equal one fresh std::normal_distribution<float> per call,
// bit for bit, and leave the engine where the distribution would, odd counts too.
TEST(NoiseRngTest, StandardNormalsEqualNormalDistributionFloat) {
  NoiseRng ref(11), rng(11);
  for (size_t n : {size_t{1}, size_t{6}, size_t{2001}, size_t{1000000}}) {
    std::normal_distribution<float> gauss(0.f, 1.f);
    std::vector<float> want(n), got(n);
    for (float& v : want) v = gauss(ref);
    rng.standard_normals(got.data(), n);
    ASSERT_EQ(std::memcmp(want.data(), got.data(), n * sizeof(float)), 0) << "n = " << n;
    ASSERT_EQ(rng(), ref()) << "engine state after " << n << " normals";
  }
  // Started at an odd place in the state block, whose last draw then opens a try.
  for (int skip = 0; skip < 311; ++skip) ASSERT_EQ(rng(), ref());
  std::normal_distribution<float> gauss(0.f, 1.f);
  std::vector<float> want(999), got(999);
  for (float& v : want) v = gauss(ref);
  rng.standard_normals(got.data(), got.size());
  ASSERT_EQ(std::memcmp(want.data(), got.data(), got.size() * sizeof(float)), 0);
  ASSERT_EQ(rng(), ref());
}

}  // namespace
}  // namespace checkout::robot_sim
