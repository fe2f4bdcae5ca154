// The colour camera's keyed noise: standard normal, a function of its key and
// pixel alone, different between frames and scenes.
#include "keyed_noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace checkout::robot_sim {
namespace {

TEST(KeyedNoiseTest, DeviatesAreStandardNormal) {
  const KeyedNormals n(NoiseKey{7, 2});
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond2 = 0;
  const int pixels = 400000;
  for (int i = 0; i < pixels; ++i) {
    float g[3];
    n.pixel(i, g);
    for (float z : g) {
      sum += z, sum2 += z * z, sum4 += double(z) * z * z * z;
      beyond2 += std::abs(z) > 2;
    }
  }
  const double m = 3.0 * pixels, mean = sum / m, var = sum2 / m - mean * mean;
  // Standard errors for 1.2 M samples: mean 0.0009, variance 0.0013, kurtosis 0.0045.
  EXPECT_NEAR(mean, 0, 0.005);
  EXPECT_NEAR(var, 1, 0.007);
  EXPECT_NEAR(sum4 / m / (var * var), 3, 0.03);
  EXPECT_NEAR(beyond2 / m, 0.0455, 0.001);  // 2 (1 - Phi(2))
}

TEST(KeyedNoiseTest, APixelsDeviatesDependOnItsKeyAndPlaceAlone) {
  float a[3], b[3], c[3], d[3];
  KeyedNormals(NoiseKey{7, 2}).pixel(123456, a);
  KeyedNormals(NoiseKey{7, 2}).pixel(123456, b);  // another object, any order
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a[i], b[i]);
  // The next frame, another scene, the neighbouring pixel: other deviates, and
  // uncorrelated (the correlation over many pixels is near 0).
  double ab = 0, aa = 0, bb = 0;
  for (int i = 0; i < 100000; ++i) {
    KeyedNormals(NoiseKey{7, 2}).pixel(i, a);
    KeyedNormals(NoiseKey{7, 3}).pixel(i, b);
    KeyedNormals(NoiseKey{8, 2}).pixel(i, c);
    KeyedNormals(NoiseKey{7, 2}).pixel(i + 1, d);
    ab += a[0] * b[0], aa += a[0] * a[0], bb += b[0] * b[0];
    EXPECT_FALSE(a[0] == b[0] && a[1] == b[1]);
    EXPECT_FALSE(a[0] == c[0] && a[1] == c[1]);
    EXPECT_FALSE(a[0] == d[0] && a[1] == d[1]);
  }
  EXPECT_NEAR(ab / std::sqrt(aa * bb), 0, 0.015);
}

TEST(KeyedNoiseTest, ARowHoldsEachPixelsDeviates) {
  const KeyedNormals n(NoiseKey{7, 2});
  const uint64_t first = 1600ull * 1199 + 3;  // far into a 2 MP frame
  std::vector<float> row(3 * 500);
  n.row(first, 500, row.data());
  int differ = 0;
  for (int u = 0; u < 500; ++u) {
    float g[3];
    n.pixel(first + u, g);
    for (int c = 0; c < 3; ++c) differ += g[c] != row[3 * u + c];
  }
  EXPECT_EQ(differ, 0);
}

// The read-out one value at a time, as the colour camera computed it before.
uint8_t read_out_one(float val, float z, bool noise, float read_var, float gain) {
  if (noise) val += std::sqrt(read_var + gain * std::max(val, 0.f)) * z;
  return static_cast<uint8_t>(std::clamp(val + 0.5f, 0.f, 255.f));
}

TEST(KeyedNoiseTest, TheRowReadOutIsTheOneValueReadOutBitForBit) {
  // Values across and beyond 0..255, halves (rounding ties), and every deviate.
  std::vector<float> x, z;
  const KeyedNormals n(NoiseKey{3, 9});
  for (int i = 0; i < 300000; ++i) {
    float g[3];
    n.pixel(i, g);
    x.push_back(-20.f + 0.001f * static_cast<float>(i));
    z.push_back(g[i % 3]);
  }
  for (float h = -3.5f; h <= 258.5f; h += 0.5f) x.push_back(h), z.push_back(0.f);
  for (float h : {-1e-30f, -0.f, 0.f, 1e-30f, 254.49998f, 254.5f, 300.f, -300.f})
    x.push_back(h), z.push_back(0.37f);
  const float read_var = 2.25f, gain = 0.04f;
  std::vector<uint8_t> noisy(x.size()), plain(x.size());
  // From an odd place, an odd count: the vector loop's head and tail too.
  read_out_noisy(x.data() + 1, z.data() + 1, static_cast<int>(x.size()) - 2, read_var, gain,
                 noisy.data() + 1);
  read_out(x.data() + 1, static_cast<int>(x.size()) - 2, plain.data() + 1);
  int differ = 0;
  for (size_t i = 1; i + 1 < x.size(); ++i) {
    differ += noisy[i] != read_out_one(x[i], z[i], true, read_var, gain);
    differ += plain[i] != read_out_one(x[i], z[i], false, read_var, gain);
  }
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace checkout::robot_sim
