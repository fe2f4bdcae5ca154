#include "checkout/artifacts.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace checkout::runner {
namespace {

std::string encode_png(const cv::Mat& m) {
  std::vector<uchar> buf;
  cv::imencode(".png", m, buf);
  return std::string(buf.begin(), buf.end());
}

cv::Mat depth_to_bgr(const checkout_depth_frame& f) {
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  cv::Mat z(h, w, CV_32F);
  float lo = std::numeric_limits<float>::max(), hi = 0;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float d = f.xyz[(static_cast<size_t>(v) * w + u) * 3 + 2];
      z.at<float>(v, u) = d;
      if (std::isfinite(d) && d > 0) {
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    }
  cv::Mat grey(h, w, CV_8U, cv::Scalar(0));
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  const float span = hi > lo ? hi - lo : 1.0f;
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const float d = z.at<float>(v, u);
      if (!std::isfinite(d) || d <= 0) continue;
      grey.at<uchar>(v, u) = static_cast<uchar>(255 - 235 * (d - lo) / span);
      mask.at<uchar>(v, u) = 255;
    }
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_TURBO);
  cv::Mat out(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr.copyTo(out, mask);
  return out;
}

// The registered intensity image when there is one (items stand out from the
// table far better than in a depth colour map), with holes in the depth marked.
cv::Mat background(const checkout_depth_frame& f) {
  if (f.intensity == nullptr) return depth_to_bgr(f);
  const int w = static_cast<int>(f.width), h = static_cast<int>(f.height);
  cv::Mat grey(h, w, CV_8U, const_cast<uint8_t*>(f.intensity));
  cv::Mat out;
  cv::cvtColor(grey, out, cv::COLOR_GRAY2BGR);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u)
      if (!std::isfinite(f.xyz[(static_cast<size_t>(v) * w + u) * 3 + 2])) out.at<cv::Vec3b>(v, u) = {90, 0, 0};
  return out;
}

}  // namespace

std::string render_grasp_overlay(const checkout_depth_frame& frame, const std::vector<checkout_grasp>& grasps,
                                 int chosen) {
  cv::Mat img = background(frame);
  for (int i = static_cast<int>(grasps.size()) - 1; i >= 0; --i) {
    const auto& g = grasps[i];
    const cv::Point a(cvRound(g.contact_px[0][0]), cvRound(g.contact_px[0][1]));
    const cv::Point b(cvRound(g.contact_px[1][0]), cvRound(g.contact_px[1][1]));
    const bool best = i == chosen;
    const cv::Scalar colour = best ? cv::Scalar(255, 255, 255) : cv::Scalar(200, 200, 200);
    cv::line(img, a, b, colour, best ? 3 : 1, cv::LINE_AA);
    cv::circle(img, a, best ? 6 : 4, cv::Scalar(255, 0, 255), -1, cv::LINE_AA);
    cv::circle(img, b, best ? 6 : 4, cv::Scalar(0, 255, 0), -1, cv::LINE_AA);
    cv::putText(img, std::to_string(i + 1), (a + b) / 2 + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX,
                best ? 0.8 : 0.5, colour, best ? 2 : 1, cv::LINE_AA);
  }
  return encode_png(img);
}

namespace {

cv::Mat to_bgr(const checkout_color_image& image) {
  const int type = image.format == CHECKOUT_PIXEL_RGB8 ? CV_8UC3 : CV_8UC1;
  cv::Mat view(static_cast<int>(image.height), static_cast<int>(image.width), type,
               const_cast<uint8_t*>(image.data), image.stride);
  cv::Mat bgr;
  if (type == CV_8UC3)
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  else
    bgr = view.clone();
  return bgr;
}

}  // namespace

std::string render_view(const checkout_color_image& image, double scale) {
  const cv::Mat bgr = to_bgr(image);
  if (!(scale > 0 && scale < 1)) return encode_png(bgr);
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(), scale, scale, cv::INTER_AREA);
  return encode_png(small);
}

std::string render_barcode_crop(const checkout_color_image& image, const checkout_barcode& read) {
  const cv::Mat bgr = to_bgr(image);
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  for (const auto& c : read.corners) {
    x0 = std::min(x0, c[0]);
    y0 = std::min(y0, c[1]);
    x1 = std::max(x1, c[0]);
    y1 = std::max(y1, c[1]);
  }
  const double mx = std::max(20.0, 0.25 * (x1 - x0)), my = std::max(20.0, 0.25 * (y1 - y0));
  cv::Rect box(cv::Point(cvFloor(x0 - mx), cvFloor(y0 - my)), cv::Point(cvCeil(x1 + mx), cvCeil(y1 + my)));
  box &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (box.width < 8 || box.height < 8) {
    cv::Mat small;
    cv::resize(bgr, small, cv::Size(), 0.25, 0.25, cv::INTER_AREA);
    return encode_png(small);
  }
  return encode_png(bgr(box));
}

std::filesystem::path artifact_folder(const std::filesystem::path& root, const std::string& checkout_id) {
  auto dir = root / checkout_id;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  return dir;
}

bool write_artifact(const std::filesystem::path& folder, const std::string& name, const std::string& bytes) noexcept {
  try {
    const auto tmp = folder / (name + ".tmp");
    {
      std::ofstream out(tmp, std::ios::binary);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!out) throw std::runtime_error("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, folder / name);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "warning artifacts: artifact " << name << " not stored: " << e.what() << std::endl;
    return false;
  }
}

}  // namespace checkout::runner
