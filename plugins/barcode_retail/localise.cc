#include "localise.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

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

}  // namespace

std::vector<Candidate> localise_barcodes(const cv::Mat& gray, const LocaliserOptions& opt) {
  CV_Assert(gray.type() == CV_8UC1 && !gray.empty());
  const double scale = std::min(1.0, static_cast<double>(opt.work_size) / std::max(gray.cols, gray.rows));
  cv::Mat small;
  if (scale < 1.0)
    cv::resize(gray, small, cv::Size(), scale, scale, cv::INTER_AREA);
  else
    small = gray;
  if (small.rows < 3 || small.cols < 3) return {};
  cv::Mat f, gx, gy;
  small.convertTo(f, CV_32F, 1.0 / 255);
  cv::Scharr(f, gx, CV_32F, 1, 0);
  cv::Scharr(f, gy, CV_32F, 0, 1);
  cv::Mat jxx = gx.mul(gx), jyy = gy.mul(gy), jxy = gx.mul(gy);
  // The window must span a few bars so it sees their common direction.
  const int win = std::max(5, static_cast<int>(std::lround(std::max(small.cols, small.rows) / 40.0)) | 1);
  cv::boxFilter(jxx, jxx, -1, {win, win});
  cv::boxFilter(jyy, jyy, -1, {win, win});
  cv::boxFilter(jxy, jxy, -1, {win, win});
  cv::Mat energy = jxx + jyy;
  cv::Mat diff = jxx - jyy, aniso;
  cv::magnitude(diff, 2 * jxy, aniso);
  cv::Mat coherence = aniso / (energy + 1e-6f);

  // Energy threshold relative to a high percentile, so contrast does not matter.
  std::vector<float> e(energy.begin<float>(), energy.end<float>());
  const size_t k = static_cast<size_t>(0.99 * (e.size() - 1));
  std::nth_element(e.begin(), e.begin() + static_cast<long>(k), e.end());
  const float e_ref = std::max(e[k], 1e-6f);
  cv::Mat mask = (coherence > opt.min_coherence) & (energy > opt.min_energy_frac * e_ref);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  // Wide bars and spaces have no gradient inside; close gaps up to a window.
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {win, win}));

  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  const double min_area = std::max(30.0, 0.002 * small.total());
  std::vector<Candidate> out;
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) < min_area) continue;
    const cv::Rect r(stats.at<int>(l, 0), stats.at<int>(l, 1), stats.at<int>(l, 2), stats.at<int>(l, 3));
    // Dominant doubled-angle direction, weighted by energy (opposite gradient signs agree).
    constexpr int kBins = 36;
    double hist[kBins] = {};
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) {
        if (labels.at<int>(y, x) != l) continue;
        const double a = std::atan2(2 * jxy.at<float>(y, x), diff.at<float>(y, x));  // (-pi, pi]
        const int b = std::clamp(static_cast<int>((a + CV_PI) / (2 * CV_PI) * kBins), 0, kBins - 1);
        hist[b] += energy.at<float>(y, x);
      }
    int best = 0;
    for (int b = 1; b < kBins; ++b)
      if (hist[b] > hist[best]) best = b;
    const double dominant = (best + 0.5) / kBins * 2 * CV_PI - CV_PI;
    // Keep the pixels that agree with it (within 15 deg of bar direction): a
    // region that touched other texture (a card edge, text) sheds it here.
    std::vector<cv::Point> pts;
    double c2 = 0, s2 = 0, coh = 0;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) {
        if (labels.at<int>(y, x) != l) continue;
        const double a = std::atan2(2 * jxy.at<float>(y, x), diff.at<float>(y, x));
        double d = std::fabs(a - dominant);
        d = std::min(d, 2 * CV_PI - d);
        if (d > 2 * 15 * CV_PI / 180 && !(energy.at<float>(y, x) < opt.min_energy_frac * e_ref)) continue;
        pts.emplace_back(x, y);
        c2 += diff.at<float>(y, x);
        s2 += 2 * jxy.at<float>(y, x);
        coh += coherence.at<float>(y, x);
      }
    if (pts.size() < min_area) continue;
    const double theta = 0.5 * std::atan2(s2, c2);  // scan direction (across the bars)
    const double ct = std::cos(theta), st = std::sin(theta);
    // Extent along and across the scan direction, robust to stray pixels.
    std::vector<double> as, bs;
    as.reserve(pts.size()), bs.reserve(pts.size());
    for (const auto& p : pts) as.push_back(p.x * ct + p.y * st), bs.push_back(-p.x * st + p.y * ct);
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
    c.coherence = coh / pts.size();
    c.score = pts.size() * c.coherence;
    out.push_back(c);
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

}  // namespace checkout::barcode_retail
