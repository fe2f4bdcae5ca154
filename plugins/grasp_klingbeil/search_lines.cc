#include "search_lines.h"

#include <cmath>
#include <numbers>

namespace checkout::grasp_klingbeil {

SearchLines::SearchLines(int width, int height, double angle_deg) : angle_deg_(angle_deg) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  du_ = std::sin(a);
  dv_ = std::cos(a);
  if (std::abs(du_) < 1e-12) du_ = 0;
  if (std::abs(dv_) < 1e-12) dv_ = 0;
  major_v_ = std::abs(dv_) >= std::abs(du_) - 1e-12;
  const double major = major_v_ ? dv_ : du_;
  const double minor = major_v_ ? du_ : dv_;
  sign_ = major >= 0 ? 1 : -1;
  slope_ = minor / major;  // minor pixels per major pixel
  spacing_ = std::abs(major);
  // Line offset o: minor = round(o + major_coord * slope).
  const int n_major = major_v_ ? height : width;
  const int n_minor = major_v_ ? width : height;
  const double lo = std::min(0.0, (n_major - 1) * slope_);
  const double hi = std::max(0.0, (n_major - 1) * slope_);
  offset0_ = static_cast<int>(std::floor(-hi)) - 1;
  const int offset1 = static_cast<int>(std::ceil(n_minor - 1 - lo)) + 1;
  // Growing o moves +1 along the minor axis; its unit perpendicular component:
  const double mu = major_v_ ? 1.0 : 0.0, mv = major_v_ ? 0.0 : 1.0;
  const double along = mu * du_ + mv * dv_;
  pu_ = mu - along * du_;
  pv_ = mv - along * dv_;
  const double pl = std::hypot(pu_, pv_);
  pu_ /= pl;
  pv_ /= pl;

  // Every pixel lies on exactly one line.
  pixels_.reserve(static_cast<size_t>(width) * height);
  begin_.reserve(static_cast<size_t>(offset1 - offset0_) + 2);
  first_pos_.reserve(static_cast<size_t>(offset1 - offset0_) + 1);
  begin_.push_back(0);
  for (int o = offset0_; o <= offset1; ++o) {
    int first = 0;
    bool any = false;
    for (int s = 0; s < n_major; ++s) {
      const int m = sign_ > 0 ? s : n_major - 1 - s;
      const int mi = static_cast<int>(std::floor(o + m * slope_ + 0.5));
      if (mi < 0 || mi >= n_minor) continue;
      const int u = major_v_ ? mi : m, v = major_v_ ? m : mi;
      if (!any) first = sign_ * m;
      any = true;
      pixels_.push_back(v * width + u);
    }
    // Keep empty lines too so that line index = o - offset0_ everywhere.
    first_pos_.push_back(first);
    begin_.push_back(static_cast<int32_t>(pixels_.size()));
  }
}

void SearchLines::locate(double u, double v, int* line, int* pos) const {
  const double major = major_v_ ? v : u;
  const double minor = major_v_ ? u : v;
  const double m = std::floor(major + 0.5);
  *line = static_cast<int>(std::floor(minor - m * slope_ + 0.5)) - offset0_;
  *pos = sign_ * static_cast<int>(m);
}

}  // namespace checkout::grasp_klingbeil
