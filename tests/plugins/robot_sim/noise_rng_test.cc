// NoiseRng must be std::mt19937_64 to the bit: the depth frames keep their noise.
#include "noise_rng.h"

#include <gtest/gtest.h>

#include <random>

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

}  // namespace
}  // namespace checkout::robot_sim
