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
    const uint64_t h = mix(base_ + index * kStep);
    out[0] = table_[h & 0xFFFF];
    out[1] = table_[(h >> 16) & 0xFFFF];
    out[2] = table_[(h >> 32) & 0xFFFF];
  }

  /// pixel() of the `n` pixels from `first` on, into out[3 n] (channels
  /// interleaved): the same deviates, the pixel's multiply turned into an add.
  /// @pre n >= 0
  void row(uint64_t first, int n, float* out) const;

  /// SplitMix64's finaliser: every input bit reaches every output bit.
  static uint64_t mix(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

 private:
  static constexpr uint64_t kStep = 0x9E3779B97F4A7C15ull;
  uint64_t base_;
  const float* table_;  // 65536 quantiles, shared and immutable
};

/// The colour sensor's read-out of `n` values of one row (channels
/// interleaved, digital numbers before rounding): each plus read and shot noise,
/// x + sqrt(read_var + gain max(x, 0)) z (z the keyed deviates), rounded to the
/// nearest DN and clamped to 0..255. Branch-free, so the compiler vectorises it;
/// the same float operations in the same order as one value at a time.
/// @pre n >= 0
void read_out_noisy(const float* x, const float* z, int n, float read_var, float gain,
                    uint8_t* out);
/// The same without noise: x rounded and clamped.
void read_out(const float* x, int n, uint8_t* out);

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_KEYED_NOISE_H_
