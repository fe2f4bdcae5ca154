#include "surface_normals.h"

#include <limits>

#include <pcl/features/integral_image_normal.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace checkout::grasp_klingbeil {

std::vector<float> estimate_normals(const PlanningImage& img, const PlannerConfig& c) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>(img.width, img.height);
  const size_t n = static_cast<size_t>(img.width) * img.height;
  for (size_t i = 0; i < n; ++i) {
    auto& p = (*cloud)[i];
    p.x = img.xyz[3 * i];
    p.y = img.xyz[3 * i + 1];
    p.z = img.xyz[3 * i + 2];
  }
  cloud->is_dense = false;

  pcl::IntegralImageNormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  ne.setNormalEstimationMethod(ne.AVERAGE_DEPTH_CHANGE);
  ne.setMaxDepthChangeFactor(static_cast<float>(c.normal_max_depth_change));
  ne.setNormalSmoothingSize(static_cast<float>(c.normal_smoothing_size));
  ne.setDepthDependentSmoothing(true);
  ne.setViewPoint(0.f, 0.f, 0.f);
  ne.setInputCloud(cloud);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);

  std::vector<float> out(3 * n, std::numeric_limits<float>::quiet_NaN());
  for (size_t i = 0; i < n; ++i) {
    const auto& q = normals[i];
    if (!std::isfinite(q.normal_x) || !std::isfinite(q.normal_y) || !std::isfinite(q.normal_z)) continue;
    float nx = q.normal_x, ny = q.normal_y, nz = q.normal_z;
    const float* p = &img.xyz[3 * i];
    if (nx * p[0] + ny * p[1] + nz * p[2] > 0) {  // point it back at the camera
      nx = -nx;
      ny = -ny;
      nz = -nz;
    }
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    if (len < 1e-6f) continue;
    out[3 * i] = nx / len;
    out[3 * i + 1] = ny / len;
    out[3 * i + 2] = nz / len;
  }
  return out;
}

}  // namespace checkout::grasp_klingbeil
