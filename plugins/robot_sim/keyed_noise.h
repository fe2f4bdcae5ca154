// The colour camera's sensor noise keyed per pixel: a deviate is a function of
// the noise key, the frame number, the pixel and the channel alone (a
// counter-based hash, nothing drawn in sequence). So a crop holds exactly the
// whole frame's pixels where it lies, and one frame's noise does not depend on
// how many frames, or which part of them, were rendered before.
#ifndef CHECKOUT_ROBOT_SIM_KEYED_NOISE_H_
#define CHECKOUT_ROBOT_SIM_KEYED_NOISE_H_

#include <cstdint>

namespace checkout::robot_sim {

/// Which frame's noise: the scene's key (noise seed and scene seed) and the
/// number of the colour frame in that scene.
struct NoiseKey {
  uint64_t seed = 0;
  uint64_t frame = 0;
};

/// Standard normal deviates for the pixels of one frame.
class KeyedNormals {
 public:
  explicit KeyedNormals(const NoiseKey& key);
  /// The three channels' deviates of pixel `index` (v * frame width + u in the
  /// whole sensor frame). Each is a quantile of the standard normal at one of
  /// 65536 equal-probability steps (mid-step, so |z| <= 4.17): the normal
  /// distribution to 1/65536 in probability, far finer than the 8-bit pixel it
  /// is added to.
  void pixel(uint64_t index, float out[3]) const {
    const uint64_t h = mix(base_ + index * 0x9E3779B97F4A7C15ull);
    out[0] = table_[h & 0xFFFF];
    out[1] = table_[(h >> 16) & 0xFFFF];
    out[2] = table_[(h >> 32) & 0xFFFF];
  }

  /// SplitMix64's finaliser: every input bit reaches every output bit.
  static uint64_t mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  uint64_t base_;
  const float* table_;  // 65536 quantiles, shared and immutable
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_KEYED_NOISE_H_
