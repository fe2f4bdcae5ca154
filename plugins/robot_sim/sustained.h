// Signals as a sensor with a 10 ms response reports them. MuJoCo now and then
// drops a contact for one 2 ms step: a held duct tape roll read 0 N on both pads
// for one step of 2780, a held soda bottle "let go" of a pad during its lift and
// was put back as slipped (11 lifts on work seeds 1-2, single and clutter, all
// still pressed at 40 N when the lift ended). A pad or wrist sensor filtered at
// 100 Hz would not see such a step; the runner judges what the sensor sees.
#ifndef CHECKOUT_ROBOT_SIM_SUSTAINED_H_
#define CHECKOUT_ROBOT_SIM_SUSTAINED_H_

#include <algorithm>

namespace checkout::robot_sim {

/// The last kSamples samples of a signal (kSamples steps of 2 ms = 10 ms).
class Sustained {
 public:
  static constexpr int kSamples = 5;

  void clear() { n_ = 0; }
  void add(double v) { window_[n_++ % kSamples] = v; }
  /// True once kSamples samples were added since clear().
  bool full() const { return n_ >= kSamples; }
  /// The level every one of the last kSamples samples stayed at or below: a low
  /// that lasted (the largest sample of the window).
  /// @pre full()
  double low() const { return *std::max_element(window_, window_ + kSamples); }
  /// The level every one of the last kSamples samples stayed at or above: a peak
  /// that lasted (the smallest sample of the window).
  /// @pre full()
  double high() const { return *std::min_element(window_, window_ + kSamples); }

 private:
  double window_[kSamples]{};
  long n_ = 0;
};

}  // namespace checkout::robot_sim

#endif  // CHECKOUT_ROBOT_SIM_SUSTAINED_H_
