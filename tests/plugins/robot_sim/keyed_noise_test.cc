// The colour camera's keyed noise: standard normal, a function of its key and
// pixel alone, different between frames and scenes.
#include "keyed_noise.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace checkout::robot_sim
