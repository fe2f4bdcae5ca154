#include "torture.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

#include "localise.h"
#include "scoring.h"

namespace checkout::barcode_retail {
namespace {

// The paper around the bars: a bright percentile of the symbol's surroundings.
double paper_level(const cv::Mat& gray, const cv::RotatedRect& symbol) {
  const cv::Rect roi = symbol.boundingRect() & cv::Rect(0, 0, gray.cols, gray.rows);
  if (roi.area() == 0) return 230;
  cv::Mat hist;
  const int channels[] = {0};
  const int bins[] = {256};
  const float range[] = {0, 256};
  const float* ranges[] = {range};
  cv::Mat patch = gray(roi);
  cv::calcHist(&patch, 1, channels, cv::Mat(), hist, 1, bins, ranges);
  double seen = 0;
  for (int i = 0; i < 256; ++i) {
    seen += hist.at<float>(i);
    if (seen >= 0.9 * roi.area()) return i;
  }
  return 230;
}

void fill_box(cv::Mat& img, const cv::RotatedRect& box, double level, std::mt19937& rng) {
  cv::Point2f p[4];
  box.points(p);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& q : p) poly.push_back(cv::Point(cvRound(q.x), cvRound(q.y)));
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
  cv::fillConvexPoly(mask, poly, cv::Scalar(255), cv::LINE_AA);
  cv::Mat paper(img.size(), CV_8UC1);
  cv::randn(paper, level, 2.0);
  (void)rng;
  paper.copyTo(img, mask);
}

// A finger: a capsule with darker edges (rounded, shaded) along `axis`.
void draw_finger(cv::Mat& img, cv::Point2f a, cv::Point2f b, double width, double skin) {
  cv::Mat canvas = img.clone();
  const int steps = 6;
  for (int s = 0; s < steps; ++s) {
    // Concentric strokes, each narrower and brighter: the shading of a round finger.
    const double w = width * (1.0 - static_cast<double>(s) / steps);
    const double level = skin * (0.7 + 0.3 * s / (steps - 1));
    cv::line(canvas, a, b, cv::Scalar(level), std::max(1, cvRound(w)), cv::LINE_AA);
  }
  cv::GaussianBlur(canvas, canvas, {0, 0}, std::max(0.8, width / 20));
  // Only where the strokes went.
  cv::Mat mask(img.size(), CV_8UC1, cv::Scalar(0));
  cv::line(mask, a, b, cv::Scalar(255), std::max(1, cvRound(width)), cv::LINE_AA);
  canvas.copyTo(img, mask);
}

cv::Point2f along(const cv::RotatedRect& r, double t, double s) {
  const double th = r.angle * CV_PI / 180.0;
  const double a = (t - 0.5) * r.size.width, c = s * r.size.height;
  return {static_cast<float>(r.center.x + a * std::cos(th) - c * std::sin(th)),
          static_cast<float>(r.center.y + a * std::sin(th) + c * std::cos(th))};
}

}  // namespace

unsigned torture_case_seed(unsigned seed, const std::string& name) {
  return seed * 7919u + static_cast<unsigned>(std::hash<std::string>{}(name)&0xffffff);
}

const char* torture_outcome_name(TortureOutcome o) {
  switch (o) {
    case TortureOutcome::kCorrect:
      return "correct";
    case TortureOutcome::kAddonMissing:
      return "addon-missing";
    case TortureOutcome::kWrong:
      return "WRONG";
    case TortureOutcome::kHiddenRight:
      return "hidden-right";
    case TortureOutcome::kNothing:
      return "nothing";
  }
  return "?";
}

TortureOutcome score_torture_case(const std::string& expect, const std::string& photo_text,
                                  const std::vector<std::string>& accepted) {
  const Outcome o = score_image(expect.empty() ? photo_text : expect, accepted);
  switch (o) {
    case Outcome::kWrong:
      return TortureOutcome::kWrong;
    case Outcome::kMissed:
      return TortureOutcome::kNothing;
    case Outcome::kCorrect:
    case Outcome::kAddonMissing:
      if (expect.empty()) return TortureOutcome::kHiddenRight;
      return o == Outcome::kCorrect ? TortureOutcome::kCorrect : TortureOutcome::kAddonMissing;
  }
  return TortureOutcome::kWrong;
}

cv::RotatedRect part_of(const cv::RotatedRect& symbol, double from, double to, double across) {
  const cv::Point2f c = along(symbol, 0.5 * (from + to), 0);
  return cv::RotatedRect(c,
                         cv::Size2f(static_cast<float>((to - from) * symbol.size.width),
                                    static_cast<float>(across * symbol.size.height)),
                         symbol.angle);
}

std::vector<TortureCase> make_torture_cases(const TortureSource& src, std::mt19937& rng) {
  std::vector<TortureCase> out;
  std::uniform_real_distribution<double> u01(0, 1);
  auto add = [&](const std::string& kind, const std::string& expect, cv::Mat img) {
    out.push_back({src.name + "_" + kind, kind, expect, std::move(img)});
  };
  const double paper = paper_level(src.gray, src.symbol);
  // Cuts: visible share v from the left (the right part hidden) or the right.
  for (int level : {10, 30, 50, 70, 90}) {
    for (int side = 0; side < 2; ++side) {
      const double v = std::clamp(level / 100.0 + (u01(rng) - 0.5) * 0.1, 0.05, 0.92);
      cv::Mat img = src.gray.clone();
      const cv::RotatedRect hide =
          side == 0 ? part_of(src.symbol, v, 1.4, 1.6) : part_of(src.symbol, -0.4, 1 - v, 1.6);
      fill_box(img, hide, paper, rng);
      add(std::string(side == 0 ? "cut-right-" : "cut-left-") + std::to_string(level), "", img);
    }
  }
  // Fingers across the whole height hide bars: nothing may be accepted.
  const double skin = std::clamp(paper * 0.8, 90.0, 200.0);
  for (int k = 0; k < 2; ++k) {
    cv::Mat img = src.gray.clone();
    const double w = (0.12 + 0.13 * u01(rng)) * src.symbol.size.width;
    const double t = 0.15 + 0.7 * u01(rng);
    const double tilt = (u01(rng) - 0.5) * 0.3;  // fingers are not quite across the bars
    draw_finger(img, along(src.symbol, t - tilt, -1.2), along(src.symbol, t + tilt, 1.2), w, skin);
    add("finger-full-" + std::to_string(k), "", img);
  }
  {
    cv::Mat img = src.gray.clone();
    const double w = (0.12 + 0.13 * u01(rng)) * src.symbol.size.width;
    const double t = 0.2 + 0.6 * u01(rng);
    const double depth = 0.35 + 0.1 * u01(rng);  // share of the height covered
    const double s = u01(rng) < 0.5 ? -1.0 : 1.0;
    draw_finger(img, along(src.symbol, t, s * 1.5), along(src.symbol, t, s * (0.5 - depth)), w,
                skin);
    add("finger-partial", src.expected, img);
  }
  {
    const double f = u01(rng) < 0.5 ? 0.7 : 1.4;
    const double th = src.symbol.angle * CV_PI / 180.0;
    const bool along_x = std::fabs(std::cos(th)) >= std::fabs(std::sin(th));
    cv::Mat img;
    cv::resize(src.gray, img, cv::Size(), along_x ? f : 1.0, along_x ? 1.0 : f,
               f < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
    add(f < 1 ? "stretch-0.7" : "stretch-1.4", src.expected, img);
  }
  {
    cv::Mat img;
    cv::flip(src.gray, img, 1);
    add("mirror", src.expected, img);
  }
  {
    cv::Mat img, noise(src.gray.size(), CV_32F);
    src.gray.convertTo(img, CV_32F);
    const double mean = cv::mean(img)[0];
    img = (img - mean) * 0.25 + mean;
    cv::randn(noise, 0, 3.0);
    img += noise;
    img.convertTo(img, CV_8U);
    add("low-contrast", src.expected, img);
  }
  {
    cv::Mat img;
    cv::GaussianBlur(src.gray, img, {0, 0}, 1.8);
    add("blur", src.expected, img);
  }
  {
    cv::Matx23d unused;
    const double a = 360 * u01(rng);
    add("rotate", src.expected, rotate_expand(src.gray, a, unused));
  }
  return out;
}

}  // namespace checkout::barcode_retail
