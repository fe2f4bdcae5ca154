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
  // The uniform floats of the state words not yet used, a block at a time;
  // u[k] is word base + k, and p_ moves with every draw as operator() would.
  float u[kN];
  int base = p_, avail = 0, at = 0;
  auto draw = [&] {
    if (at == avail) {
      if (p_ >= kN) refill();
      base = p_;
      avail = kN - base;
      for (int k = 0; k < avail; ++k) u[k] = to_canonical(temper(x_[base + k]));
      at = 0;
    }
    ++p_;
    return u[at++];
  };
  // The polar method exactly as libstdc++ writes it (bits/random.tcc), so the
  // floats round the same way: 2u - 1 in double, the rest in float. In blocks:
  // the accepted pairs first, then their logarithms, then the rest, so that the
  // slow divisions and roots of neighbouring pairs overlap.
  constexpr size_t kBlock = 512;
  float xs[kBlock], ys[kBlock], r2s[kBlock], logs[kBlock];
  for (size_t done = 0; done < n;) {
    const size_t pairs = std::min(kBlock, (n - done + 1) / 2);
    for (size_t j = 0; j < pairs; ++j) {
      float x, y, r2;
      do {
        x = static_cast<float>(2.0f * draw() - 1.0);
        y = static_cast<float>(2.0f * draw() - 1.0);
        r2 = x * x + y * y;
      } while (r2 > 1.0f || r2 == 0.0f);
      xs[j] = x, ys[j] = y, r2s[j] = r2;
    }
    for (size_t j = 0; j < pairs; ++j) logs[j] = std::log(r2s[j]);
    // The distribution hands out y first and keeps x; "* 1 + 0" is its
    // stddev and mean (which also turn -0 into +0).
    float* o = out + done;
    const size_t full = std::min(pairs, (n - done) / 2);
    for (size_t j = 0; j < full; ++j) {
      const float mult = std::sqrt(-2 * logs[j] / r2s[j]);
      o[2 * j] = ys[j] * mult * 1.0f + 0.0f;
      o[2 * j + 1] = xs[j] * mult * 1.0f + 0.0f;
    }
    if (full < pairs) o[2 * full] = ys[full] * std::sqrt(-2 * logs[full] / r2s[full]) * 1.0f + 0.0f;
    done += 2 * pairs;
  }
}

}  // namespace checkout::robot_sim
