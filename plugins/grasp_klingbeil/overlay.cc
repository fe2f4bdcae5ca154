#include "overlay.h"

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace checkout::grasp_klingbeil {
namespace {

cv::Mat background(const LoadedFrame& f) {
  cv::Mat img(f.height, f.width, CV_8UC3, cv::Scalar(0, 0, 0));
  if (!f.rgb.empty()) {
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u) {
        const uint8_t* p = &f.rgb[3 * (static_cast<size_t>(v) * f.width + u)];
        img.at<cv::Vec3b>(v, u) = cv::Vec3b(p[2], p[1], p[0]);
      }
    return img;
  }
  float lo = INFINITY, hi = -INFINITY;
  for (size_t i = 2; i < f.xyz.size(); i += 3)
    if (f.xyz[i] > 0) {
      lo = std::min(lo, f.xyz[i]);
      hi = std::max(hi, f.xyz[i]);
    }
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const float z = f.xyz[3 * (static_cast<size_t>(v) * f.width + u) + 2];
      if (!(z > 0)) continue;
      const auto g = static_cast<uint8_t>(255.0f - 200.0f * (z - lo) / std::max(1e-6f, hi - lo));
      img.at<cv::Vec3b>(v, u) = cv::Vec3b(g, g, g);
    }
  return img;
}

}  // namespace

void write_overlay_png(const std::string& path, const LoadedFrame& frame, const std::vector<Grasp>& grasps,
                       const std::string& caption) {
  cv::Mat img = background(frame);
  for (int r = static_cast<int>(grasps.size()) - 1; r >= 0; --r) {
    const Grasp& g = grasps[r];
    const cv::Scalar colour = !g.collision_free ? cv::Scalar(60, 60, 255)
                              : r == 0          ? cv::Scalar(0, 255, 0)
                                                : cv::Scalar(0, 220, 255);
    const cv::Point2d a(g.contact_px[0][0], g.contact_px[0][1]), b(g.contact_px[1][0], g.contact_px[1][1]);
    const int thick = r == 0 ? 2 : 1;
    cv::line(img, a, b, colour, thick, cv::LINE_AA);
    cv::circle(img, a, 4, colour, thick, cv::LINE_AA);
    cv::circle(img, b, 4, colour, thick, cv::LINE_AA);
    const cv::Point2d mid = 0.5 * (a + b);
    const std::string label = std::to_string(r + 1);
    cv::putText(img, label, mid + cv::Point2d(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(img, label, mid + cv::Point2d(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1, cv::LINE_AA);
  }
  if (!caption.empty()) {
    cv::putText(img, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw FrameError(path + ": cannot write PNG: " + e.what());
  }
  if (!ok) throw FrameError(path + ": cannot write PNG");
}

}  // namespace checkout::grasp_klingbeil
