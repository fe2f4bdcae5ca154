#include "keyed_noise.h"

#include <cmath>
#include <vector>

namespace checkout::robot_sim {
namespace {

// Phi^-1(p) for p in (0, 0.5]: Newton steps on erfc from the tail's
// -sqrt(-2 ln p), which lies left of the root (one step over it, then
// monotone), to double precision; the table is made once.
double normal_quantile(double p) {
  double z = -std::sqrt(-2 * std::log(p));
  for (int i = 0; i < 60; ++i) {
    const double cdf = 0.5 * std::erfc(-z / std::sqrt(2.0));
    const double pdf = std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
    const double step = (cdf - p) / pdf;
    z -= step;
    if (std::abs(step) < 1e-13) break;
  }
  return z;
}

const std::vector<float>& quantiles() {
  static const std::vector<float> table = [] {
    std::vector<float> t(65536);
    for (int i = 0; i < 32768; ++i) {
      // Symmetric by construction, so the mean is exactly 0.
      const float z = static_cast<float>(normal_quantile((i + 0.5) / 65536.0));
      t[i] = z;
      t[65535 - i] = -z;
    }
    return t;
  }();
  return table;
}

}  // namespace

KeyedNormals::KeyedNormals(const NoiseKey& key)
    : base_(mix(key.seed ^ mix(key.frame + 0x632BE59BD9B4E019ull))), table_(quantiles().data()) {}

void KeyedNormals::row(uint64_t first, int n, float* out) const {
  // base + i kStep for i = first, first + 1, ...: modulo 2^64 each add is exact.
  uint64_t x = base_ + first * kStep;
  for (int u = 0; u < n; ++u, x += kStep, out += 3) {
    const uint64_t h = mix(x);
    out[0] = table_[h & 0xFFFF];
    out[1] = table_[(h >> 16) & 0xFFFF];
    out[2] = table_[(h >> 32) & 0xFFFF];
  }
}

namespace {

// std::clamp(x + 0.5f, 0.f, 255.f) as two selects (the same value for every
// number), then truncation: a byte.
inline uint8_t to_dn(float x) {
  float r = x + 0.5f;
  r = r < 0.f ? 0.f : r;
  r = 255.f < r ? 255.f : r;
  return static_cast<uint8_t>(static_cast<int>(r));
}

}  // namespace

// This file is compiled with -O3 -fno-math-errno (CMakeLists.txt): the loops
// below vectorise; neither flag changes a result (no reassociation, no
// contraction: the baseline x86-64 target has no FMA).
// On AVX2 machines 8 values a step (the same IEEE operations, the target has no FMA).
__attribute__((target_clones("avx2", "default"))) void read_out_noisy(const float* x,
                                                                      const float* z, int n,
                                                                      float read_var, float gain,
                                                                      uint8_t* out) {
  for (int i = 0; i < n; ++i) {
    const float v = x[i];
    const float signal = v < 0.f ? 0.f : v;  // std::max(v, 0.f)
    out[i] = to_dn(v + std::sqrt(read_var + gain * signal) * z[i]);
  }
}

void read_out(const float* x, int n, uint8_t* out) {
  for (int i = 0; i < n; ++i) out[i] = to_dn(x[i]);
}

}  // namespace checkout::robot_sim
