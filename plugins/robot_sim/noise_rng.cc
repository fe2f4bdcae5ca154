#include "noise_rng.h"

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

}  // namespace checkout::robot_sim
