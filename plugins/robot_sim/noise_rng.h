#ifndef CHECKOUT_ROBOT_SIM_NOISE_RNG_H_
#define CHECKOUT_ROBOT_SIM_NOISE_RNG_H_

#include <cstddef>
#include <cstdint>

namespace checkout::robot_sim {

/// The cameras' noise generator: the std::mt19937_64 sequence (the same numbers
/// from the same seed, so every frame keeps its pixels), with a bulk path for the
/// colour camera's 5.8 M samples per frame. libstdc++'s refill branches on each
/// word's low bit, which mispredicts half the time; this one does not.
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

  /// `n` samples of std::normal_distribution<float>(0, 1) drawn from this engine by
  /// a fresh distribution object (libstdc++'s polar method: the same floats and the
  /// same engine state afterwards; an odd `n` drops the pair's second value as the
  /// distribution object's end would).
  void standard_normals(float* out, size_t n);

 private:
  static constexpr int kN = 312, kM = 156;
  static result_type temper(result_type y) {
    y ^= (y >> 29) & 0x5555555555555555ull;
    y ^= (y << 17) & 0x71d67fffeda60000ull;
    y ^= (y << 37) & 0xfff7eee000000000ull;
    return y ^ (y >> 43);
  }
  void refill();
  /// std::generate_canonical<float, 24> of the next number.
  float canonical();

  result_type x_[kN];
  int p_ = kN;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_NOISE_RNG_H_
