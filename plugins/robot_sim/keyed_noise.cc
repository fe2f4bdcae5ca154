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

}  // namespace checkout::robot_sim
