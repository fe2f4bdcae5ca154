#include "overlay.h"

#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "image_files.h"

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

void draw_text(cv::Mat& img, const std::string& text, cv::Point at) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

// The table tinted blue, the workspace outline in cyan.
void draw_support(cv::Mat& img, const LoadedFrame& f, const PlanReport& rep,
                  const PlannerConfig& c) {
  if (rep.plane_estimated) {
    const Plane& pl = rep.support.plane;
    for (int v = 0; v < f.height; ++v)
      for (int u = 0; u < f.width; ++u) {
        const float* p = &f.xyz[3 * (static_cast<size_t>(v) * f.width + u)];
        if (!(p[2] > 0) ||
            std::abs(pl.distance(Eigen::Vector3d(p[0], p[1], p[2]))) > c.plane_distance_threshold)
          continue;
        cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
        px = cv::Vec3b(static_cast<uint8_t>(0.5 * px[0] + 127), static_cast<uint8_t>(0.6 * px[1]),
                       static_cast<uint8_t>(0.6 * px[2]));
      }
  }
  const Intrinsics& k = f.intrinsics;
  for (const auto& seg : rep.workspace_outline) {
    // Segments are split so that parts in front of the camera are still drawn.
    constexpr int kPieces = 32;
    for (int s = 0; s < kPieces; ++s) {
      const Eigen::Vector3d a = seg[0] + (seg[1] - seg[0]) * (static_cast<double>(s) / kPieces);
      const Eigen::Vector3d b = seg[0] + (seg[1] - seg[0]) * (static_cast<double>(s + 1) / kPieces);
      if (a.z() < 0.05 || b.z() < 0.05) continue;
      const cv::Point2d pa(k.fx * a.x() / a.z() + k.cx, k.fy * a.y() / a.z() + k.cy);
      const cv::Point2d pb(k.fx * b.x() / b.z() + k.cx, k.fy * b.y() / b.z() + k.cy);
      cv::line(img, pa, pb, cv::Scalar(255, 255, 0), 2, cv::LINE_AA);
    }
  }
}

std::string support_line(const PlanReport& rep, size_t grasps) {
  char buf[160];
  if (rep.plane_estimated)
    std::snprintf(
        buf, sizeof buf, "table: n (%.2f %.2f %.2f), %.2f m below the camera, %.0f %% of points",
        rep.support.plane.normal.x(), rep.support.plane.normal.y(), rep.support.plane.normal.z(),
        rep.support.plane.offset, 100 * rep.support.inlier_share);
  else if (!rep.support.note.empty())
    std::snprintf(buf, sizeof buf, "%s: camera view only", rep.support.note.substr(0, 80).c_str());
  else
    std::snprintf(buf, sizeof buf, "camera pose given");
  std::string s = buf;
  if (rep.all_colliding)
    s += " | all grasps collide";
  else if (grasps == 0)
    s += " | no grasp";
  return s;
}

}  // namespace

void write_overlay_png(const std::string& path, const LoadedFrame& frame,
                       const std::vector<Grasp>& grasps, const std::string& caption,
                       const PlanReport* report, const PlannerConfig* config) {
  cv::Mat img = background(frame);
  const PlannerConfig defaults;
  if (report) draw_support(img, frame, *report, config ? *config : defaults);
  for (int r = static_cast<int>(grasps.size()) - 1; r >= 0; --r) {
    const Grasp& g = grasps[r];
    const cv::Scalar colour = !g.collision_free ? cv::Scalar(60, 60, 255)
                              : r == 0          ? cv::Scalar(0, 255, 0)
                                                : cv::Scalar(0, 220, 255);
    const cv::Point2d a(g.contact_px[0][0], g.contact_px[0][1]),
        b(g.contact_px[1][0], g.contact_px[1][1]);
    const int thick = r == 0 ? 2 : 1;
    cv::line(img, a, b, colour, thick, cv::LINE_AA);
    cv::circle(img, a, 4, colour, thick, cv::LINE_AA);
    cv::circle(img, b, 4, colour, thick, cv::LINE_AA);
    const cv::Point2d mid = 0.5 * (a + b);
    const std::string label = std::to_string(r + 1);
    cv::putText(img, label, mid + cv::Point2d(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(img, label, mid + cv::Point2d(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 1,
                cv::LINE_AA);
  }
  if (!caption.empty()) draw_text(img, caption, {8, 20});
  if (report) draw_text(img, support_line(*report, grasps.size()), {8, 40});
  std::vector<uint8_t> rgb(static_cast<size_t>(img.rows) * img.cols * 3);
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
      uint8_t* out = &rgb[3 * (static_cast<size_t>(v) * img.cols + u)];
      out[0] = px[2];
      out[1] = px[1];
      out[2] = px[0];
    }
  write_rgb_png(path, img.cols, img.rows, rgb.data());
}

}  // namespace checkout::grasp_klingbeil
