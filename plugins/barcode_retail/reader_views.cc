#include "reader_views.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace checkout::barcode_retail {

cv::Matx23d then_scale(const cv::Matx23d& m, const cv::Matx23d& f) {
  return cv::Matx23d(f(0, 0) * m(0, 0), f(0, 0) * m(0, 1), f(0, 0) * m(0, 2) + f(0, 2),
                     f(1, 1) * m(1, 0), f(1, 1) * m(1, 1), f(1, 1) * m(1, 2) + f(1, 2));
}

Point map_point(const cv::Matx23d& m, Point p) {
  return {static_cast<float>(m(0, 0) * p.u + m(0, 1) * p.v + m(0, 2)),
          static_cast<float>(m(1, 0) * p.u + m(1, 1) * p.v + m(1, 2))};
}

View full_view(const cv::Mat& gray) {
  View v;
  v.image = gray;
  v.to_image = cv::Matx23d(1, 0, 0, 0, 1, 0);
  v.name = "full";
  const double sy = gray.rows < kMinRows ? static_cast<double>(kMinRows) / gray.rows : 1.0;
  const double sx = gray.cols < kMinRows ? static_cast<double>(kMinRows) / gray.cols : 1.0;
  if (sx > 1 || sy > 1) {
    cv::resize(gray, v.image, cv::Size(), sx, sy, cv::INTER_LINEAR);
    v.to_image = cv::Matx23d(1 / sx, 0, 0, 0, 1 / sy, 0);
  }
  return v;
}

// The whole frame. In a large frame zbar scans only its textured part: a frame
// of the simulated cell is two thirds flat backdrop, and zbar's scan of every
// row and column of it was a fifth of a simulated checkout's CPU. ZXing still
// gets the whole frame (on its textured part alone it lost a read: it picks its
// scan rows by the image's height).
View whole_view(const cv::Mat& gray) {
  View v = full_view(gray);
  if (gray.total() <= kFullFrameMaxPixels) return v;
  const cv::Rect r = textured_bounds(gray);
  if (r.area() < 0.8 * static_cast<double>(gray.total())) v.zbar_part = r;
  return v;
}

View filtered(const View& v, Filter f) {
  if (f == Filter::kNone) return v;
  View out = v;
  // View pixels per photo pixel along the view's rows.
  const double scale = 1.0 / std::max(1e-6, std::hypot(v.to_image(0, 0), v.to_image(1, 0)));
  out.image = apply_filter(f, v.image, scale);
  out.filter = f;
  out.name = v.name + filter_name(f);
  return out;
}

// Deconvolves `gray` around `c` into `out` (the photo deconvolved where
// enhanced views are cut from it; deconvolution is the expensive filter, and at
// photo resolution its kernel is a few pixels wide). Overlaps are taken from
// `gray` again, so the order of regions does not matter.
void deblur_region(const cv::Mat& gray, const Candidate& c, cv::Mat& out) {
  cv::RotatedRect grown = c.box;
  grown.size.width *= 1.8f, grown.size.height = grown.size.height * 1.8f + 16;
  const cv::Rect roi = grown.boundingRect() & cv::Rect(0, 0, gray.cols, gray.rows);
  if (roi.area() > 0)
    deconvolve_gaussian(gray(roi), kDeblurSigma, kDeblurIterations).copyTo(out(roi));
}

View rotated_view(const View& full, double deg, std::string name) {
  View v;
  v.image = rotate_expand(full.image, deg, v.to_image);
  v.to_image = then_scale(v.to_image, full.to_image);
  v.name = std::move(name);
  return v;
}

View doubled_view(const View& whole) {
  View up;
  cv::resize(whole.image, up.image, cv::Size(), 2, 2, cv::INTER_CUBIC);
  const cv::Matx23d& m = whole.to_image;
  up.to_image = cv::Matx23d(m(0, 0) / 2, 0, m(0, 2), 0, m(1, 1) / 2, m(1, 2));
  up.name = "up2";
  up.fine = true;
  return up;
}

View padded_view(const View& full) {
  const int pad = std::max(16, std::max(full.image.cols, full.image.rows) / 10);
  View v;
  cv::copyMakeBorder(full.image, v.image, pad, pad, pad, pad, cv::BORDER_CONSTANT,
                     cv::Scalar(cv::mean(full.image.row(0))[0]));
  const cv::Matx23d& f = full.to_image;
  v.to_image =
      cv::Matx23d(f(0, 0), 0, f(0, 2) - f(0, 0) * pad, 0, f(1, 1), f(1, 2) - f(1, 1) * pad);
  v.name = "padded";
  return v;
}

View crop_view(const cv::Mat& gray, const cv::RotatedRect& box, double margin, double target_len,
               std::string name) {
  View v;
  v.image = aligned_crop(gray, box, margin, kMinRows, target_len, v.to_image);
  v.name = std::move(name);
  v.aligned = true;
  return v;
}

cv::RotatedRect box_along(const std::vector<Point>& pts, double t) {
  const double ct = std::cos(t), st = std::sin(t);
  double a0 = 1e18, a1 = -1e18, b0 = 1e18, b1 = -1e18, cu = 0, cv_ = 0;
  for (const Point& p : pts) cu += p.u / pts.size(), cv_ += p.v / pts.size();
  for (const Point& p : pts) {
    const double a = (p.u - cu) * ct + (p.v - cv_) * st, b = -(p.u - cu) * st + (p.v - cv_) * ct;
    a0 = std::min(a0, a), a1 = std::max(a1, a), b0 = std::min(b0, b), b1 = std::max(b1, b);
  }
  const double len = std::max(a1 - a0, 16.0);
  const double across = std::max(b1 - b0, 0.3 * len);
  return cv::RotatedRect(
      cv::Point2f(static_cast<float>(cu + 0.5 * (a0 + a1) * ct - 0.5 * (b0 + b1) * st),
                  static_cast<float>(cv_ + 0.5 * (a0 + a1) * st + 0.5 * (b0 + b1) * ct)),
      cv::Size2f(static_cast<float>(len), static_cast<float>(across)),
      static_cast<float>(t * 180 / CV_PI));
}

cv::RotatedRect box_along_scan(const std::vector<Point>& pts, const View& v) {
  return box_along(pts, std::atan2(v.to_image(1, 0), v.to_image(0, 0)));
}

// The box to re-read `o` from. A view that was not turned upright scans its rows
// whatever the bars' angle, so there the direction comes from the localiser
// region the read lies in, if any.
cv::RotatedRect box_of_read(const Observation& o, const View& v,
                            const std::vector<Candidate>& found) {
  const std::vector<Point> pts(o.corners.begin(), o.corners.end());
  if (!v.aligned) {
    cv::Point2f centre(0, 0);
    for (const Point& p : pts) centre += cv::Point2f(p.u / 4, p.v / 4);
    for (const Candidate& c : found) {
      cv::Point2f q[4];
      c.box.points(q);
      if (cv::pointPolygonTest(std::vector<cv::Point2f>(q, q + 4), centre, false) >= 0)
        return box_along(pts, c.box.angle * CV_PI / 180.0);
    }
  }
  return box_along_scan(pts, v);
}

std::array<Point, 4> corners_of(const cv::RotatedRect& r) {
  cv::Point2f p[4];
  r.points(p);  // bottom-left, top-left, top-right, bottom-right
  return {Point{p[1].x, p[1].y}, Point{p[2].x, p[2].y}, Point{p[3].x, p[3].y},
          Point{p[0].x, p[0].y}};
}

}  // namespace checkout::barcode_retail
