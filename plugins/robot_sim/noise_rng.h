#ifndef CHECKOUT_ROBOT_SIM_NOISE_RNG_H_
#define CHECKOUT_ROBOT_SIM_NOISE_RNG_H_

#include <cstdint>

namespace checkout::robot_sim {

/// The depth camera's noise generator: the std::mt19937_64 sequence (the same
/// numbers from the same seed, so every depth frame keeps its noise).
/// libstdc++'s refill branches on each word's low bit, which mispredicts half the
/// time; this one does not. (The colour camera's noise is keyed per pixel:
/// keyed_noise.h.)
class NoiseRng {
 public:
  using result_type = uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }

  explicit NoiseRng(result_type seed = 5489u) { this->seed(seed); }
  /// std::mt19937_64::seed's state from `s`.
  void seed(result_type s);
  result_type operator()() {
    if (p_ >= kN) refill();
    return temper(x_[p_++]);
  }


 private:
  static constexpr int kN = 312, kM = 156;
  static result_type temper(result_type y) {
    y ^= (y >> 29) & 0x5555555555555555ull;
    y ^= (y << 17) & 0x71d67fffeda60000ull;
    y ^= (y << 37) & 0xfff7eee000000000ull;
    return y ^ (y >> 43);
  }
  void refill();

  result_type x_[kN];
  int p_ = kN;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_NOISE_RNG_H_
