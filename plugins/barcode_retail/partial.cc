#include "partial.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

namespace checkout::barcode_retail {
namespace {

// Bilinear grey value at (u, v), NaN outside the image.
double sample(const cv::Mat& g, double u, double v) {
  if (u < 0 || v < 0 || u > g.cols - 1 || v > g.rows - 1)
    return std::numeric_limits<double>::quiet_NaN();
  const int u0 = std::min(static_cast<int>(u), g.cols - 2 < 0 ? 0 : g.cols - 2);
  const int v0 = std::min(static_cast<int>(v), g.rows - 2 < 0 ? 0 : g.rows - 2);
  const int u1 = std::min(u0 + 1, g.cols - 1), v1 = std::min(v0 + 1, g.rows - 1);
  const double fu = u - u0, fv = v - v0;
  const auto at = [&](int r, int c) { return static_cast<double>(g.at<uint8_t>(r, c)); };
  return (1 - fv) * ((1 - fu) * at(v0, u0) + fu * at(v0, u1)) +
         fv * ((1 - fu) * at(v1, u0) + fu * at(v1, u1));
}

}  // namespace

int symbol_modules(const std::string& s, size_t digits) {
  if (s == "EAN-13" || s == "UPC-A") return 95;
  if (s == "EAN-8") return 67;
  if (s == "UPC-E") return 51;
  if (s == "DataBarLimited")
    return 73;  // first bar to last bar (the guard's space merges with the quiet zone)
  if (s == "ITF-14") return 135;
  if (s == "ITF") return static_cast<int>(9 * digits + 9);
  return 0;
}

BarRun measure_bar_run(const cv::Mat& gray, Point centre, double theta, double a0, double a1,
                       int modules) {
  assert(gray.type() == CV_8UC1 && a1 > a0 && modules > 0);
  BarRun run;
  run.decoded0 = run.bars0 = a0;
  run.decoded1 = run.bars1 = a1;
  const double len = a1 - a0;
  double m = len / modules;
  run.module_px = m;
  const double step = std::clamp(m / 4, 0.2, 1.0);
  const double reach = 50 * m;
  const double ct = std::cos(theta), st = std::sin(theta);
  // A thin band across the scan line: a few parallel lines, averaged.
  const double across = std::max(1.0, 0.03 * len);
  std::vector<double> t, p;
  for (double x = a0 - reach; x <= a1 + reach; x += step) {
    double sum = 0;
    int n = 0;
    for (int k = -2; k <= 2; ++k) {
      const double u = centre.u + x * ct - k * across * st, v = centre.v + x * st + k * across * ct;
      const double val = sample(gray, u, v);
      if (!std::isnan(val)) sum += val, ++n;
    }
    t.push_back(x);
    p.push_back(n == 5 ? sum / n : std::numeric_limits<double>::quiet_NaN());
  }
  std::vector<double> inside;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= a0 && t[i] <= a1 && !std::isnan(p[i])) inside.push_back(p[i]);
  if (inside.size() < 8) return run;
  std::sort(inside.begin(), inside.end());
  const double lo = inside[inside.size() / 10], hi = inside[inside.size() * 9 / 10];
  if (hi - lo < 12) return run;  // too little contrast to tell bars from paper
  const double mid = 0.5 * (lo + hi), h = 0.15 * (hi - lo);
  // Mid-level crossings with hysteresis; outside the image there are none.
  std::vector<double> edges;
  int state = 0;  // -1 dark, +1 light, 0 unknown
  for (size_t i = 0; i < t.size(); ++i) {
    if (std::isnan(p[i])) {
      state = 0;
      continue;
    }
    const int s = p[i] < mid - h ? -1 : p[i] > mid + h ? 1 : state;
    if (state != 0 && s != state) edges.push_back(t[i]);
    state = s;
  }
  // The module from the bars themselves: the decoders' outlines can be
  // shorter than the symbol (zbar's is where its scan lines ended), which
  // would shrink a module measured from the outline. A quarter of the
  // elements inside are the narrowest (EAN: about 40 % are 1 module).
  std::vector<double> inner;
  for (size_t i = 1; i < edges.size(); ++i)
    if (edges[i - 1] >= a0 && edges[i] <= a1) inner.push_back(edges[i] - edges[i - 1]);
  if (inner.size() >= 10) {
    std::nth_element(inner.begin(), inner.begin() + inner.size() / 4, inner.end());
    m = std::max(m, inner[inner.size() / 4]);
    run.module_px = m;
  }
  const double gap = kQuietModules * m;
  double right = a1;
  for (double e : edges)
    if (e > a1 - 2 * m) {
      if (e - right >= gap) break;
      right = std::max(right, e);
    }
  double left = a0;
  for (auto it = edges.rbegin(); it != edges.rend(); ++it)
    if (*it < a0 + 2 * m) {
      if (left - *it >= gap) break;
      left = std::min(left, *it);
    }
  run.bars0 = left;
  run.bars1 = right;
  // Bars resuming past a gap narrower than an occluder: `dir` +1 right, -1 left.
  auto resumes_after = [&](double end, int dir) {
    std::vector<double> d;
    for (double e : edges)
      if (dir * (e - end) > 0) d.push_back(dir * (e - end));
    std::sort(d.begin(), d.end());
    if (d.empty() || d.front() > kOccluderModules * m) return false;
    int n = 1;
    for (size_t i = 1; i < d.size() && d[i] - d[i - 1] < gap; ++i) ++n;
    return n >= kResumeEdges;
  };
  run.resumes = resumes_after(right, 1) || resumes_after(left, -1);
  // A printed mark in the quiet zone (EAN's '>', a digit) is a few edges; a
  // longer symbol's bars are many.
  int right_edges = 0, left_edges = 0;
  for (double e : edges)
    right_edges += e > a1 + m && e <= right, left_edges += e < a0 - m && e >= left;
  run.partial = (right - a1 > kOverhangModules * m && right_edges >= kOverhangEdges) ||
                (a0 - left > kOverhangModules * m && left_edges >= kOverhangEdges);
  return run;
}

}  // namespace checkout::barcode_retail
