#include "experiment_report.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace checkout::robot_sim {

Interval wilson95(int k, int n) {
  if (n <= 0) return {0, 1};
  const double z = 1.96, p = double(k) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2) / (1 + z2n);
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / (1 + z2n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

void ProgressBar::update(int done, const std::string& label) {
  const int width = 30, filled = total_ > 0 ? width * done / total_ : width;
  std::fprintf(stderr, "\r[%s%s] %d/%d %-40.40s", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total_, label.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() { std::fprintf(stderr, "\n"); }

void print_table(std::FILE* out, const std::string& title, const std::vector<std::string>& rows,
                 const std::map<std::string, Tally>& tallies) {
  std::fprintf(out, "\n%s\n", title.c_str());
  std::fprintf(out, "%-22s %9s %7s %15s  %s\n", "", "success", "rate", "95% (Wilson)", "failures");
  int k = 0, n = 0;
  std::vector<double> rates;
  std::map<std::string, int> all_fail;
  for (const auto& r : rows) {
    const Tally& t = tallies.at(r);
    const Interval ci = wilson95(t.successes, t.trials);
    std::string fails;
    for (const auto& [cls, c] : t.failures) {
      fails += cls + " " + std::to_string(c) + "  ";
      all_fail[cls] += c;
    }
    std::fprintf(out, "%-22s %4d/%-4d %6.1f%% %6.1f-%5.1f%%  %s\n", r.c_str(), t.successes, t.trials,
                 100.0 * t.successes / std::max(1, t.trials), 100 * ci.lo, 100 * ci.hi, fails.c_str());
    k += t.successes;
    n += t.trials;
    if (t.trials > 0) rates.push_back(double(t.successes) / t.trials);
  }
  double mean = 0, var = 0;
  for (double r : rates) mean += r / rates.size();
  for (double r : rates) var += (r - mean) * (r - mean) / std::max<size_t>(1, rates.size() - 1);
  const Interval ci = wilson95(k, n);
  std::string fails;
  for (const auto& [cls, c] : all_fail) fails += cls + " " + std::to_string(c) + "  ";
  std::fprintf(out, "%-22s %4d/%-4d %6.1f%% %6.1f-%5.1f%%  %s\n", "total", k, n, 100.0 * k / std::max(1, n),
               100 * ci.lo, 100 * ci.hi, fails.c_str());
  std::fprintf(out, "%-22s %.1f +- %.1f %% (per-row rates, as the paper's Mean/Std)\n", "mean/std", 100 * mean,
               100 * std::sqrt(var));
}

void write_grasp_png(const std::string& path, const checkout_depth_frame& f, const checkout_grasp* g,
                     const std::string& caption) {
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  std::vector<float> zs;
  for (int i = 0; i < w * h; ++i)
    if (!std::isnan(f.xyz[3 * i + 2])) zs.push_back(f.xyz[3 * i + 2]);
  float lo = 0.5f, hi = 1.5f;
  if (!zs.empty()) {
    std::sort(zs.begin(), zs.end());
    lo = zs[zs.size() / 50];
    hi = zs[zs.size() - 1 - zs.size() / 50];
  }
  cv::Mat grey(h, w, CV_8UC1), colour;
  cv::Mat holes(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float z = f.xyz[3 * (v * w + u) + 2];
      if (std::isnan(z)) {
        holes.at<uint8_t>(v, u) = 255;
        grey.at<uint8_t>(v, u) = 0;
      } else {
        grey.at<uint8_t>(v, u) = static_cast<uint8_t>(std::clamp(255.0 * (hi - z) / std::max(hi - lo, 1e-3f), 0.0, 255.0));
      }
    }
  cv::applyColorMap(grey, colour, cv::COLORMAP_TURBO);
  colour.setTo(cv::Scalar(0, 0, 0), holes);
  if (g) {
    const cv::Point a(cvRound(g->contact_px[0][0]), cvRound(g->contact_px[0][1]));
    const cv::Point b(cvRound(g->contact_px[1][0]), cvRound(g->contact_px[1][1]));
    cv::line(colour, a, b, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
    cv::circle(colour, a, 5, cv::Scalar(0, 0, 255), 2, cv::LINE_AA);
    cv::circle(colour, b, 5, cv::Scalar(255, 0, 0), 2, cv::LINE_AA);
  }
  cv::putText(colour, caption, cv::Point(8, h - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!cv::imwrite(path, colour)) throw std::runtime_error("cannot write " + path);
}

}  // namespace checkout::robot_sim
