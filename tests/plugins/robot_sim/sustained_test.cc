#include "sustained.h"

#include <gtest/gtest.h>

namespace checkout::robot_sim {
namespace {

TEST(Sustained, OneSampleDropoutIsNotALow) {
  Sustained s;
  for (double v : {40.0, 40.0, 0.0, 40.0, 40.0}) s.add(v);
  ASSERT_TRUE(s.full());
  EXPECT_EQ(s.low(), 40.0);
}

TEST(Sustained, ALowThatLastsTheWindowIsALow) {
  Sustained s;
  s.add(40.0);
  for (int k = 0; k < Sustained::kSamples; ++k) s.add(0.5);
  EXPECT_EQ(s.low(), 0.5);
}

TEST(Sustained, OneSampleImpulseIsNotAPeak) {
  Sustained s;
  for (double v : {1.0, 1.0, 30.0, 1.0, 1.0}) s.add(v);
  EXPECT_EQ(s.high(), 1.0);
  for (int k = 0; k < Sustained::kSamples; ++k) s.add(30.0);
  EXPECT_EQ(s.high(), 30.0);
}

TEST(Sustained, FullOnlyAfterAWindowSinceClear) {
  Sustained s;
  for (int k = 0; k < Sustained::kSamples; ++k) s.add(1.0);
  s.clear();
  for (int k = 1; k < Sustained::kSamples; ++k) {
    s.add(2.0);
    EXPECT_FALSE(s.full()) << k << " samples";
  }
  s.add(2.0);
  EXPECT_TRUE(s.full());
  EXPECT_EQ(s.low(), 2.0);
}

}  // namespace
}  // namespace checkout::robot_sim
