#include "checkout/table_check.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace checkout::runner {

void apply_json(const nlohmann::json& j, TableCheckConfig& c) {
  if (!j.is_object()) throw std::invalid_argument("expected an object");
  for (const auto& [k, v] : j.items()) {
    if (k == "min_height_m" || k == "max_height_m") {
      if (!v.is_number()) throw std::invalid_argument(k + ": expected a number");
      (k == "min_height_m" ? c.min_height_m : c.max_height_m) = v.get<double>();
    } else if (k == "min_blob_px") {
      if (!v.is_number_integer() || v.get<int64_t>() < 1 || v.get<int64_t>() > 1000000)
        throw std::invalid_argument(k + ": expected an integer between 1 and 1000000");
      c.min_blob_px = v.get<int>();
    } else if (k == "workspace_x" || k == "workspace_y") {
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
          !(v[0].get<double>() < v[1].get<double>()))
        throw std::invalid_argument(k + ": expected [low, high] in metres with low < high");
      (k == "workspace_x" ? c.workspace_x : c.workspace_y) = {v[0].get<double>(),
                                                              v[1].get<double>()};
    } else {
      throw std::invalid_argument(k + ": unknown field");
    }
  }
  if (!(c.min_height_m > 0 && c.min_height_m < c.max_height_m))
    throw std::invalid_argument("min_height_m must be > 0 and below max_height_m");
}

nlohmann::json to_json(const TableCheckConfig& c) {
  return {{"min_height_m", c.min_height_m},
          {"max_height_m", c.max_height_m},
          {"min_blob_px", c.min_blob_px},
          {"workspace_x", c.workspace_x},
          {"workspace_y", c.workspace_y}};
}

bool camera_pose_unknown(const checkout_pose& p) {
  const double* q = p.orientation;
  return p.position[0] == 0 && p.position[1] == 0 && p.position[2] == 0 && std::abs(q[0]) == 1 &&
         q[1] == 0 && q[2] == 0 && q[3] == 0;
}

TableCheck check_table(const checkout_depth_frame& frame, const TableCheckConfig& c,
                       std::vector<TableBlob>* blobs) {
  if (blobs) blobs->clear();
  if (!(c.workspace_x[0] < c.workspace_x[1]) || !(c.workspace_y[0] < c.workspace_y[1]))
    throw std::invalid_argument(
        "table check: workspace ranges must be [low, high] with low < high");
  if (!(c.min_height_m < c.max_height_m))
    throw std::invalid_argument("table check: min_height_m must be below max_height_m");
  if (c.min_blob_px < 1) throw std::invalid_argument("table check: min_blob_px must be at least 1");
  TableCheck out;
  if (camera_pose_unknown(frame.camera_pose)) return out;
  out.pose_known = true;
  // Rotation of the unit quaternion (w, x, y, z), camera optical frame -> base.
  const double w = frame.camera_pose.orientation[0], x = frame.camera_pose.orientation[1],
               y = frame.camera_pose.orientation[2], z = frame.camera_pose.orientation[3];
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  const double a = w / n, b = x / n, cq = y / n, d = z / n;
  const double R[3][3] = {{1 - 2 * (cq * cq + d * d), 2 * (b * cq - a * d), 2 * (b * d + a * cq)},
                          {2 * (b * cq + a * d), 1 - 2 * (b * b + d * d), 2 * (cq * d - a * b)},
                          {2 * (b * d - a * cq), 2 * (cq * d + a * b), 1 - 2 * (b * b + cq * cq)}};
  const double* t = frame.camera_pose.position;
  const size_t W = frame.width, H = frame.height;
  std::vector<std::array<float, 3>> base(blobs ? W * H : 0);
  std::vector<float> height(W * H, 0.0f);
  std::vector<uint8_t> raised(W * H, 0);
  for (size_t i = 0; i < W * H; ++i) {
    const float* p = frame.xyz + 3 * i;
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    double q[3];
    for (int r = 0; r < 3; ++r) q[r] = R[r][0] * p[0] + R[r][1] * p[1] + R[r][2] * p[2] + t[r];
    if (q[0] < c.workspace_x[0] || q[0] > c.workspace_x[1] || q[1] < c.workspace_y[0] ||
        q[1] > c.workspace_y[1])
      continue;
    if (q[2] < c.min_height_m || q[2] > c.max_height_m) continue;
    raised[i] = 1;
    height[i] = static_cast<float>(q[2]);
    if (blobs) base[i] = {static_cast<float>(q[0]), static_cast<float>(q[1]), static_cast<float>(q[2])};
  }
  // 8-connected groups of raised pixels; an item's outline breaks up at depth
  // dropouts, so diagonal neighbours join it.
  std::vector<uint8_t> seen(W * H, 0);
  std::vector<size_t> stack;
  for (size_t s = 0; s < W * H; ++s) {
    if (!raised[s] || seen[s]) continue;
    int size = 0;
    double top = 0;
    TableBlob blob;
    seen[s] = 1;
    stack.assign(1, s);
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      ++size;
      top = std::max(top, static_cast<double>(height[i]));
      const long u = static_cast<long>(i % W), v = static_cast<long>(i / W);
      if (blobs) {
        blob.pixels.push_back(static_cast<uint32_t>(i));
        blob.points.push_back(base[i]);
        if (u == 0 || v == 0 || u + 1 == static_cast<long>(W) || v + 1 == static_cast<long>(H))
          blob.cut_points.push_back(base[i]);
      }
      for (long dv = -1; dv <= 1; ++dv)
        for (long du = -1; du <= 1; ++du) {
          const long uu = u + du, vv = v + dv;
          if (uu < 0 || vv < 0 || uu >= static_cast<long>(W) || vv >= static_cast<long>(H))
            continue;
          const size_t j = static_cast<size_t>(vv) * W + static_cast<size_t>(uu);
          if (raised[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
    }
    if (size < c.min_blob_px) continue;
    ++out.blobs;
    out.raised_px += size;
    out.max_height_m = std::max(out.max_height_m, top);
    if (blobs) {
      blob.top_m = top;
      blobs->push_back(std::move(blob));
    }
  }
  out.clear = out.blobs == 0;
  return out;
}

}  // namespace checkout::runner
