// The parallel pixel lines of one search angle: the columns of the paper's rotated
// image, walked in the original image so no depth is resampled.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SEARCH_LINES_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SEARCH_LINES_H_

#include <cstdint>
#include <vector>

namespace checkout::grasp_klingbeil {

/// Lines of direction (du, dv) = (sin a, cos a): a = 0 walks down the columns, 90
/// along the rows. Every pixel lies on exactly one line. A line steps one pixel per
/// step along its major axis; "pos" is the major coordinate signed so that it grows
/// along the walk.
class SearchLines {
 public:
  /// @pre width, height > 0.
  SearchLines(int width, int height, double angle_deg);

  double angle_deg() const { return angle_deg_; }
  int count() const { return static_cast<int>(first_pos_.size()); }
  /// Pixel indices of line l, in walking order.
  const int32_t* pixels(int l) const { return pixels_.data() + begin_[l]; }
  int length(int l) const { return begin_[l + 1] - begin_[l]; }
  int first_pos(int l) const { return first_pos_[l]; }
  /// Unit image direction of the walk.
  double du() const { return du_; }
  double dv() const { return dv_; }
  /// Unit image direction in which the line index grows.
  double perp_u() const { return pu_; }
  double perp_v() const { return pv_; }
  /// Perpendicular distance between neighbouring lines, pixels.
  double spacing() const { return spacing_; }
  /// Line through image point (u, v) (may be out of range) and its pos there.
  void locate(double u, double v, int* line, int* pos) const;

 private:
  double angle_deg_, du_, dv_, pu_, pv_, spacing_, slope_;
  bool major_v_;
  int sign_, offset0_;
  std::vector<int32_t> pixels_, begin_, first_pos_;
};

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_SEARCH_LINES_H_
