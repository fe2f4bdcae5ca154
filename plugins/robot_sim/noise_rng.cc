#include "noise_rng.h"

#include <cmath>

namespace checkout::robot_sim {
namespace {

constexpr uint64_t kUpper = ~uint64_t{0} << 31, kLower = ~kUpper;
constexpr uint64_t kMatrixA = 0xb5026f5aa96619e9ull;

// One word of the twist, the low bit's matrix term by mask instead of a branch.
inline uint64_t twist(uint64_t self, uint64_t next, uint64_t far) {
  const uint64_t y = (self & kUpper) | (next & kLower);
  return far ^ (y >> 1) ^ (-(y & 1) & kMatrixA);
}

}  // namespace

void NoiseRng::seed(result_type s) {
  x_[0] = s;
  for (int i = 1; i < kN; ++i) {
    uint64_t v = x_[i - 1];
    v ^= v >> 62;
    v *= 6364136223846793005ull;
    v += static_cast<uint64_t>(i);
    x_[i] = v;
  }
  p_ = kN;
}

void NoiseRng::refill() {
  for (int k = 0; k < kN - kM; ++k) x_[k] = twist(x_[k], x_[k + 1], x_[k + kM]);
  for (int k = kN - kM; k < kN - 1; ++k) x_[k] = twist(x_[k], x_[k + 1], x_[k + kM - kN]);
  x_[kN - 1] = twist(x_[kN - 1], x_[0], x_[kM - 1]);
  p_ = 0;
}

float NoiseRng::canonical() {
  // libstdc++: float(x - min) * 1, divided by float(2^64); 1 becomes the float below.
  const float r = static_cast<float>((*this)()) / 18446744073709551616.0f;
  return r >= 1.0f ? 0.99999994f : r;
}

void NoiseRng::standard_normals(float* out, size_t n) {
  // The polar method exactly as libstdc++ writes it (bits/random.tcc), so the
  // floats round the same way: 2u - 1 in double, the rest in float.
  for (size_t i = 0; i < n; i += 2) {
    float x, y, r2;
    do {
      x = static_cast<float>(2.0f * canonical() - 1.0);
      y = static_cast<float>(2.0f * canonical() - 1.0);
      r2 = x * x + y * y;
    } while (r2 > 1.0f || r2 == 0.0f);
    const float mult = std::sqrt(-2 * std::log(r2) / r2);
    // The distribution hands out y first and keeps x; "* 1 + 0" is its
    // stddev and mean (which also turn -0 into +0).
    out[i] = y * mult * 1.0f + 0.0f;
    if (i + 1 < n) out[i + 1] = x * mult * 1.0f + 0.0f;
  }
}

}  // namespace checkout::robot_sim
