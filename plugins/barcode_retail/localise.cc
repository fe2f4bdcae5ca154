#include "localise.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace checkout::barcode_retail {
namespace {

double border_mean(const cv::Mat& gray) {
  const int w = gray.cols, h = gray.rows;
  double sum = cv::sum(gray.row(0))[0] + cv::sum(gray.row(h - 1))[0];
  double n = 2.0 * w;
  if (h > 2) {
    sum += cv::sum(gray.col(0).rowRange(1, h - 1))[0] + cv::sum(gray.col(w - 1).rowRange(1, h - 1))[0];
    n += 2.0 * (h - 2);
  }
  return sum / n;
}

cv::Matx23d invert(const cv::Matx23d& m) {
  cv::Matx23d inv;
  cv::invertAffineTransform(m, inv);
  return inv;
}

// Two regions of one symbol split at a wide bar or space: same direction,
// side by side along the scan line. Returns the union when they are.
std::optional<Candidate> merge_collinear(const Candidate& x, const Candidate& y) {
  double d = std::fmod(std::fabs(x.box.angle - y.box.angle), 180.0);
  d = std::min(d, 180.0 - d);
  if (d > 10) return std::nullopt;
  const double t = x.box.angle * CV_PI / 180, ct = std::cos(t), st = std::sin(t);
  auto along = [&](cv::Point2f p) { return p.x * ct + p.y * st; };
  auto across = [&](cv::Point2f p) { return -p.x * st + p.y * ct; };
  const double h = std::max(x.box.size.height, y.box.size.height);
  if (std::fabs(across(x.box.center) - across(y.box.center)) > 0.5 * h) return std::nullopt;
  const double xa0 = along(x.box.center) - x.box.size.width / 2, xa1 = xa0 + x.box.size.width;
  const double ya0 = along(y.box.center) - y.box.size.width / 2, ya1 = ya0 + y.box.size.width;
  const double gap = std::max(xa0, ya0) - std::min(xa1, ya1);
  if (gap > 0.5 * h) return std::nullopt;
  const double a0 = std::min(xa0, ya0), a1 = std::max(xa1, ya1);
  const double wx = x.score, wy = y.score;
  const double b = (across(x.box.center) * wx + across(y.box.center) * wy) / (wx + wy);
  const double am = 0.5 * (a0 + a1);
  Candidate m;
  m.box = cv::RotatedRect(cv::Point2f(static_cast<float>(am * ct - b * st), static_cast<float>(am * st + b * ct)),
                          cv::Size2f(static_cast<float>(a1 - a0), static_cast<float>(h)), x.box.angle);
  m.coherence = (x.coherence * wx + y.coherence * wy) / (wx + wy);
  m.score = wx + wy;
  return m;
}

}  // namespace

std::vector<Candidate> localise_barcodes(const cv::Mat& gray, const LocaliserOptions& opt) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  const double scale = std::min(1.0, static_cast<double>(opt.work_size) / std::max(gray.cols, gray.rows));
  // Buffers live per thread: fresh multi-MB Mats each call cost more in page
  // faults than the arithmetic.
  thread_local struct {
    cv::Mat small, f, gx, gy, jxx, jyy, jxy, bxx, byy, bxy, energy, diff, aniso, coherence, two_xy;
    cv::Mat mask, labels, stats, centroids, angle2;
    std::vector<float> e;
  } b;
  cv::Mat small;
  if (scale < 1.0) {
    cv::resize(gray, b.small, cv::Size(), scale, scale, cv::INTER_AREA);
    small = b.small;
  } else {
    small = gray;
  }
  if (small.rows < 3 || small.cols < 3) return {};
  small.convertTo(b.f, CV_32F, 1.0 / 255);
  cv::Scharr(b.f, b.gx, CV_32F, 1, 0);
  cv::Scharr(b.f, b.gy, CV_32F, 0, 1);
  cv::multiply(b.gx, b.gx, b.jxx);
  cv::multiply(b.gy, b.gy, b.jyy);
  cv::multiply(b.gx, b.gy, b.jxy);
  // The window must span a few bars so it sees their common direction.
  const int win = std::max(5, static_cast<int>(std::lround(std::max(small.cols, small.rows) / 40.0)) | 1);
  cv::boxFilter(b.jxx, b.bxx, -1, {win, win});
  cv::boxFilter(b.jyy, b.byy, -1, {win, win});
  cv::boxFilter(b.jxy, b.bxy, -1, {win, win});
  const cv::Mat &jxy = b.bxy;
  cv::add(b.bxx, b.byy, b.energy);
  cv::subtract(b.bxx, b.byy, b.diff);
  cv::multiply(b.bxy, 2.0, b.two_xy);
  cv::magnitude(b.diff, b.two_xy, b.aniso);
  cv::add(b.energy, 1e-6, b.f);
  cv::divide(b.aniso, b.f, b.coherence);
  const cv::Mat &energy = b.energy, &diff = b.diff, &coherence = b.coherence;

  // Energy threshold relative to a high percentile, so contrast does not matter.
  b.e.assign(energy.begin<float>(), energy.end<float>());
  std::vector<float>& e = b.e;
  const size_t k = static_cast<size_t>(0.99 * (e.size() - 1));
  std::nth_element(e.begin(), e.begin() + static_cast<long>(k), e.end());
  const float e_ref = std::max(e[k], 1e-6f);
  cv::Mat& mask = b.mask;
  mask = (coherence > opt.min_coherence) & (energy > opt.min_energy_frac * e_ref);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  // Wide bars and spaces have no gradient inside; close gaps up to a window.
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {win, win}));

  cv::Mat &labels = b.labels, &stats = b.stats, &centroids = b.centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  const double min_area = std::max(30.0, 0.002 * small.total());
  // One pass per statistic over the label image (components can be many and
  // their bounding boxes large, so never loop per component over its box).
  constexpr int kBins = 36;
  std::vector<char> big(n, 0);
  for (int l = 1; l < n; ++l) big[l] = stats.at<int>(l, cv::CC_STAT_AREA) >= min_area;
  cv::Mat& angle2 = b.angle2;  // doubled gradient angle, (-pi, pi]
  angle2.create(small.size(), CV_32F);
  std::vector<double> hist(static_cast<size_t>(n) * kBins, 0.0);
  for (int y = 0; y < small.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    const float *d = diff.ptr<float>(y), *xy = jxy.ptr<float>(y), *en = energy.ptr<float>(y);
    float* an = angle2.ptr<float>(y);
    for (int x = 0; x < small.cols; ++x) {
      if (!big[lab[x]]) continue;
      an[x] = std::atan2(2 * xy[x], d[x]);
      const int bin = std::clamp(static_cast<int>((an[x] + CV_PI) / (2 * CV_PI) * kBins), 0, kBins - 1);
      hist[static_cast<size_t>(lab[x]) * kBins + bin] += en[x];
    }
  }
  std::vector<double> dominant(n, 0.0);
  for (int l = 1; l < n; ++l) {
    if (!big[l]) continue;
    const double* h = &hist[static_cast<size_t>(l) * kBins];
    const int best = static_cast<int>(std::max_element(h, h + kBins) - h);
    dominant[l] = (best + 0.5) / kBins * 2 * CV_PI - CV_PI;
  }
  // Keep the pixels that agree with their region's direction (within 15 deg of
  // the bars): a region that touched other texture (a card edge, text) sheds
  // it here. Gap pixels filled by the closing have little energy and stay.
  struct Acc {
    std::vector<cv::Point> pts;
    double c2 = 0, s2 = 0, coh = 0;
  };
  std::vector<Acc> acc(n);
  const float e_keep = static_cast<float>(opt.min_energy_frac * e_ref);
  for (int y = 0; y < small.rows; ++y) {
    const int* lab = labels.ptr<int>(y);
    const float *d = diff.ptr<float>(y), *xy = jxy.ptr<float>(y), *en = energy.ptr<float>(y);
    const float *an = angle2.ptr<float>(y), *co = coherence.ptr<float>(y);
    for (int x = 0; x < small.cols; ++x) {
      const int l = lab[x];
      if (!big[l]) continue;
      double dd = std::fabs(an[x] - dominant[l]);
      dd = std::min(dd, 2 * CV_PI - dd);
      if (dd > 2 * 15 * CV_PI / 180 && en[x] >= e_keep) continue;
      Acc& a = acc[l];
      a.pts.emplace_back(x, y);
      a.c2 += d[x];
      a.s2 += 2 * xy[x];
      a.coh += co[x];
    }
  }
  std::vector<Candidate> out;
  for (int l = 1; l < n; ++l) {
    Acc& a = acc[l];
    if (!big[l] || a.pts.size() < min_area) continue;
    const double theta = 0.5 * std::atan2(a.s2, a.c2);  // scan direction (across the bars)
    const double ct = std::cos(theta), st = std::sin(theta);
    // Extent along and across the scan direction, robust to stray pixels.
    std::vector<double> as, bs;
    as.reserve(a.pts.size()), bs.reserve(a.pts.size());
    for (const auto& p : a.pts) as.push_back(p.x * ct + p.y * st), bs.push_back(-p.x * st + p.y * ct);
    auto quantile = [](std::vector<double>& v, double q) {
      auto it = v.begin() + static_cast<long>(q * (v.size() - 1));
      std::nth_element(v.begin(), it, v.end());
      return *it;
    };
    const double a0 = quantile(as, 0.01), a1 = quantile(as, 0.99), b0 = quantile(bs, 0.01), b1 = quantile(bs, 0.99);
    const double am = 0.5 * (a0 + a1), bm = 0.5 * (b0 + b1);
    const cv::Point2f centre(static_cast<float>((am * ct - bm * st + 0.5) / scale),
                             static_cast<float>((am * st + bm * ct + 0.5) / scale));
    Candidate c;
    c.box = cv::RotatedRect(centre, cv::Size2f(static_cast<float>((a1 - a0 + 1) / scale), static_cast<float>((b1 - b0 + 1) / scale)),
                            static_cast<float>(theta * 180.0 / CV_PI));
    c.coherence = a.coh / a.pts.size();
    c.score = a.pts.size() * c.coherence;
    out.push_back(c);
  }
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < out.size() && !merged; ++i)
      for (size_t j = i + 1; j < out.size() && !merged; ++j)
        if (auto m = merge_collinear(out[i], out[j])) {
          out[i] = *m;
          out.erase(out.begin() + static_cast<long>(j));
          merged = true;
        }
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  // A weaker region centred inside a stronger one of the same direction is the
  // same symbol seen twice.
  std::vector<Candidate> kept;
  for (const Candidate& c : out) {
    bool dup = false;
    for (const Candidate& k : kept) {
      double d = std::fabs(c.box.angle - k.box.angle);
      d = std::fmod(d, 180.0);
      d = std::min(d, 180.0 - d);
      std::vector<cv::Point2f> hull;
      cv::Point2f p[4];
      k.box.points(p);
      hull.assign(p, p + 4);
      if (d < 10 && cv::pointPolygonTest(hull, c.box.center, false) >= 0) dup = true;
    }
    if (!dup) kept.push_back(c);
    if (static_cast<int>(kept.size()) == opt.max_candidates) break;
  }
  return kept;
}

std::vector<Candidate> localise_within(const cv::Mat& gray, const Candidate& parent, const LocaliserOptions& opt) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  cv::Matx23d m;
  const cv::Mat crop = aligned_crop(gray, parent.box, 0.1, 32, opt.work_size, m);
  LocaliserOptions inner = opt;
  inner.min_energy_frac = opt.inner_energy_frac;
  std::vector<Candidate> out;
  for (const Candidate& c : localise_barcodes(crop, inner)) {
    if (c.box.size.area() > 0.5 * crop.total()) continue;
    // Crop directions -> image directions; the crop may be scaled unevenly.
    const double a = c.box.angle * CV_PI / 180.0, ca = std::cos(a), sa = std::sin(a);
    const cv::Vec2d along(m(0, 0) * ca + m(0, 1) * sa, m(1, 0) * ca + m(1, 1) * sa);
    const cv::Vec2d across(-m(0, 0) * sa + m(0, 1) * ca, -m(1, 0) * sa + m(1, 1) * ca);
    const cv::Point2f p = c.box.center;
    Candidate k = c;
    k.box = cv::RotatedRect(
        cv::Point2f(static_cast<float>(m(0, 0) * p.x + m(0, 1) * p.y + m(0, 2)), static_cast<float>(m(1, 0) * p.x + m(1, 1) * p.y + m(1, 2))),
        cv::Size2f(static_cast<float>(c.box.size.width * cv::norm(along)), static_cast<float>(c.box.size.height * cv::norm(across))),
        static_cast<float>(std::atan2(along[1], along[0]) * 180.0 / CV_PI));
    out.push_back(k);
  }
  return out;
}

cv::Mat aligned_crop(const cv::Mat& gray, const cv::RotatedRect& box, double margin, int min_rows,
                     double target_len, cv::Matx23d& to_image) {
  const double len = box.size.width * (1 + 2 * margin);
  const double across = box.size.height * (1 + 2 * margin) + 8;
  // Upscale short symbols; never shrink (modules would merge).
  const double sx = std::clamp(target_len / std::max(len, 1.0), 1.0, 3.0);
  const double sy = std::max(sx, min_rows / std::max(across, 1.0));
  const int out_w = std::max(8, static_cast<int>(std::lround(len * sx)));
  const int out_h = std::max(min_rows, static_cast<int>(std::lround(across * sy)));
  const double t = box.angle * CV_PI / 180.0, ct = std::cos(t), st = std::sin(t);
  // crop (x, y) -> image: centre + R(t) * ((x - w/2) / sx, (y - h/2) / sy)
  cv::Matx23d m(ct / sx, -st / sy, 0, st / sx, ct / sy, 0);
  m(0, 2) = box.center.x - m(0, 0) * out_w / 2.0 - m(0, 1) * out_h / 2.0;
  m(1, 2) = box.center.y - m(1, 0) * out_w / 2.0 - m(1, 1) * out_h / 2.0;
  to_image = m;
  cv::Mat out;
  cv::warpAffine(gray, out, m, {out_w, out_h}, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(border_mean(gray)));
  return out;
}

int count_bar_edges(const cv::Mat& gray, const cv::RotatedRect& box, int min_swing) {
  cv::Matx23d m;
  const cv::Mat crop = aligned_crop(gray, box, 0.0, 32, 0.0, m);  // photo resolution along the scan
  int best = 0;
  constexpr int kLines = 9;
  for (int k = 0; k < kLines; ++k) {
    // Scan lines over the middle 60 % across the region, each 3 rows averaged.
    const int y = static_cast<int>(crop.rows * (0.2 + 0.6 * k / (kLines - 1)));
    const int y0 = std::clamp(y - 1, 0, crop.rows - 1), y1 = std::clamp(y + 1, 0, crop.rows - 1);
    cv::Mat line;
    cv::reduce(crop.rowRange(y0, y1 + 1), line, 0, cv::REDUCE_AVG, CV_32F);
    const float* v = line.ptr<float>(0);
    int edges = 0, dir = 0;  // dir: +1 rising, -1 falling, 0 not yet known
    float lo = v[0], hi = v[0];
    for (int x = 1; x < line.cols; ++x) {
      hi = std::max(hi, v[x]), lo = std::min(lo, v[x]);
      if (dir >= 0 && hi - v[x] > min_swing) {  // fell from a peak
        ++edges, dir = -1, lo = v[x];
      } else if (dir <= 0 && v[x] - lo > min_swing) {  // rose from a trough
        ++edges, dir = 1, hi = v[x];
      }
    }
    best = std::max(best, edges);
  }
  return best;
}

cv::Mat rotate_expand(const cv::Mat& gray, double deg, cv::Matx23d& to_image) {
  const cv::Point2f c(gray.cols / 2.0f, gray.rows / 2.0f);
  cv::Mat r = cv::getRotationMatrix2D(c, deg, 1.0);
  const cv::Rect2f bb = cv::RotatedRect(c, gray.size(), static_cast<float>(deg)).boundingRect2f();
  r.at<double>(0, 2) += bb.width / 2.0 - c.x;
  r.at<double>(1, 2) += bb.height / 2.0 - c.y;
  const cv::Size size(static_cast<int>(std::ceil(bb.width)), static_cast<int>(std::ceil(bb.height)));
  cv::Mat out;
  cv::warpAffine(gray, out, r, size, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(border_mean(gray)));
  to_image = invert(cv::Matx23d(r));
  return out;
}

cv::Rect textured_bounds(const cv::Mat& gray, int min_range, int margin_px) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  constexpr int kBlock = 4;
  cv::Mat means;
  cv::resize(gray, means, cv::Size(std::max(1, gray.cols / kBlock), std::max(1, gray.rows / kBlock)), 0, 0,
             cv::INTER_AREA);
  cv::Mat hi, lo;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::dilate(means, hi, k);
  cv::erode(means, lo, k);
  const cv::Mat textured = (hi - lo) > min_range;
  std::vector<cv::Point> at;
  cv::findNonZero(textured, at);
  if (at.empty()) return {};
  const cv::Rect b = cv::boundingRect(at);
  const double sx = static_cast<double>(gray.cols) / means.cols, sy = static_cast<double>(gray.rows) / means.rows;
  const auto down8 = [](int x) { return x / 8 * 8; };
  const int x0 = std::max(0, down8(static_cast<int>(std::floor(b.x * sx)) - margin_px));
  const int y0 = std::max(0, down8(static_cast<int>(std::floor(b.y * sy)) - margin_px));
  const int x1 = std::min(gray.cols, static_cast<int>(std::ceil(b.br().x * sx)) + margin_px);
  const int y1 = std::min(gray.rows, static_cast<int>(std::ceil(b.br().y * sy)) + margin_px);
  return {x0, y0, x1 - x0, y1 - y0};
}

}  // namespace checkout::barcode_retail
