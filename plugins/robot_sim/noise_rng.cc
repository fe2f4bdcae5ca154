#include "noise_rng.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace checkout::robot_sim {
namespace {

constexpr uint64_t kUpper = ~uint64_t{0} << 31, kLower = ~kUpper;
constexpr uint64_t kMatrixA = 0xb5026f5aa96619e9ull;

// One word of the twist, the low bit's matrix term by mask instead of a branch.
inline uint64_t twist(uint64_t self, uint64_t next, uint64_t far) {
  const uint64_t y = (self & kUpper) | (next & kLower);
  return far ^ (y >> 1) ^ (-(y & 1) & kMatrixA);
}

// libstdc++'s generate_canonical<float, 24>: float(x - min) * 1, divided by
// float(2^64) (exact: a power of two); 1 becomes the float below it. The
// conversion rounds to nearest as the compiler's own does, but without its branch
// on the top bit (a coin flip here): at 2^63 or more, halved with the lost bit
// kept sticky, which rounds the same; the two are chosen by mask.
inline float to_canonical(uint64_t x) {
  const float low = static_cast<float>(static_cast<int64_t>(x));
  const float high = 2.0f * static_cast<float>(static_cast<int64_t>((x >> 1) | (x & 1)));
  uint32_t lo, hi;
  std::memcpy(&lo, &low, 4);
  std::memcpy(&hi, &high, 4);
  const uint32_t top = static_cast<uint32_t>(static_cast<int64_t>(x) >> 63);
  const uint32_t bits = (hi & top) | (lo & ~top);
  float f;
  std::memcpy(&f, &bits, 4);
  const float r = f * 0x1p-64f;
  return r >= 1.0f ? 0.99999994f : r;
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

float NoiseRng::canonical() { return to_canonical((*this)()); }

void NoiseRng::standard_normals(float* out, size_t n) {
  // libstdc++'s polar method (bits/random.tcc): draw u, v; x = 2u - 1 (in double,
  // rounded to float), y = 2v - 1; r2 = x x + y y; try again while r2 > 1 or
  // r2 == 0; then y m and x m with m = sqrt(-2 log(r2) / r2), y first. Every try
  // takes two draws, so the tries are the draws in pairs: each block of state
  // words is tested without a branch (a try fails one time in five, a coin the
  // branch predictor cannot call), the accepted ones kept in order, and only
  // then come the logarithms and roots, which overlap when independent.
  const size_t pairs = (n + 1) / 2;
  size_t done = 0;
  bool carried = false;  // a block's odd last draw, the first of the next try
  float carry = 0;
  float u[kN + 1], xs[kN / 2 + 1], ys[kN / 2 + 1], r2s[kN / 2 + 1], logs[kN / 2 + 1];
  while (done < pairs) {
    if (p_ >= kN) refill();
    const int start = p_;
    int m = 0;
    if (carried) u[m++] = carry;
    for (int k = start; k < kN; ++k) u[m++] = to_canonical(temper(x_[k]));
    const size_t need = pairs - done;
    size_t kept = 0;
    int tries = 0;
    for (; tries < m / 2 && kept < need; ++tries) {
      const float x = static_cast<float>(2.0f * u[2 * tries] - 1.0);
      const float y = static_cast<float>(2.0f * u[2 * tries + 1] - 1.0);
      const float r2 = x * x + y * y;
      xs[kept] = x, ys[kept] = y, r2s[kept] = r2;
      kept += !(r2 > 1.0f || r2 == 0.0f);
    }
    if (kept == need) {
      p_ = start + 2 * tries - (carried ? 1 : 0);
      carried = false;
    } else {
      carried = m % 2 == 1;
      if (carried) carry = u[m - 1];
      p_ = kN;
    }
    for (size_t j = 0; j < kept; ++j) logs[j] = std::log(r2s[j]);
    // "* 1 + 0" is the distribution's stddev and mean (which turn -0 into +0).
    float* o = out + 2 * done;
    for (size_t j = 0; j < kept; ++j) {
      const float mult = std::sqrt(-2 * logs[j] / r2s[j]);
      o[2 * j] = ys[j] * mult * 1.0f + 0.0f;
      if (2 * (done + j) + 1 < n) o[2 * j + 1] = xs[j] * mult * 1.0f + 0.0f;
    }
    done += kept;
  }
}

}  // namespace checkout::robot_sim
