#include "scene_check.h"

#include <cmath>

#include <pcl/ModelCoefficients.h>
#include <pcl/PointIndices.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace checkout::grasp_klingbeil {

SceneTruth scene_truth(const LoadedFrame& f) {
  const size_t n = static_cast<size_t>(f.width) * f.height;
  SceneTruth t;
  t.object.assign(n, -1);
  if (!f.label.empty()) {
    t.from_labels = true;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t l = f.label[i];
      if (l == 0 || !(f.xyz[3 * i + 2] > 0)) continue;
      t.object[i] = l >= 20 ? static_cast<int>(l / 10) : 0;
    }
    return t;
  }
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::vector<size_t> pixel;
  for (size_t i = 0; i < n; ++i) {
    if (!(f.xyz[3 * i + 2] > 0)) continue;
    cloud->push_back({f.xyz[3 * i], f.xyz[3 * i + 1], f.xyz[3 * i + 2]});
    pixel.push_back(i);
    t.object[i] = 1;
  }
  const size_t total = cloud->size();
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setModelType(pcl::SACMODEL_PLANE);
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(0.015);
  seg.setMaxIterations(500);
  for (int plane = 0; plane < 4 && cloud->size() > total / 10; ++plane) {
    seg.setInputCloud(cloud);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeff;
    seg.segment(inliers, coeff);
    if (inliers.indices.size() < total / 10) break;
    std::vector<char> is_in(cloud->size(), 0);
    for (int i : inliers.indices) is_in[i] = 1;
    auto rest = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    std::vector<size_t> rest_pixel;
    for (size_t i = 0; i < cloud->size(); ++i) {
      if (is_in[i]) {
        t.object[pixel[i]] = 0;
      } else {
        rest->push_back((*cloud)[i]);
        rest_pixel.push_back(pixel[i]);
      }
    }
    cloud = rest;
    pixel = std::move(rest_pixel);
  }
  return t;
}

GraspCheck check_grasp(const SceneTruth& t, const LoadedFrame& f, const Grasp& g) {
  GraspCheck r;
  for (int c = 0; c < 2; ++c) {
    // A contact on a ragged silhouette may fall on a pixel without depth: walk
    // from it toward the other contact, as the closing finger would, to the first
    // pixel with depth (at most 12 px).
    const double u0 = g.contact_px[c][0], v0 = g.contact_px[c][1];
    const double du = g.contact_px[1 - c][0] - u0, dv = g.contact_px[1 - c][1] - v0;
    const double len = std::max(1e-9, std::hypot(du, dv));
    for (int step = 0; step <= 12 && step <= len; ++step) {
      const int u = static_cast<int>(std::lround(u0 + step * du / len));
      const int v = static_cast<int>(std::lround(v0 + step * dv / len));
      if (u < 0 || v < 0 || u >= f.width || v >= f.height) break;
      const int id = t.object[static_cast<size_t>(v) * f.width + u];
      if (id >= 0) {
        r.object[c] = id;
        break;
      }
    }
  }
  r.on_object = r.object[0] > 0 && r.object[1] > 0;
  r.same_object = r.on_object && r.object[0] == r.object[1];
  return r;
}

}  // namespace checkout::grasp_klingbeil
