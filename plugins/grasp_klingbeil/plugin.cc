// The grasp_klingbeil plugin: the Planner behind the SDK's C ABI.
#include <cmath>
#include <stdexcept>

#include "checkout/plugin.h"
#include "checkout/plugin_guard.h"
#include "planner.h"

namespace checkout::grasp_klingbeil {
namespace {

struct PlannerInstance : sdk::Instance {
  explicit PlannerInstance(const char* config_json) : planner(config_from_json(config_json)) {}
  Planner planner;
};

Eigen::Isometry3d camera_pose(const checkout_pose& p) {
  const double* q = p.orientation;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(norm - 1.0) < 1e-3))
    throw sdk::InvalidInput("frame.camera_pose.orientation is not a unit quaternion (w, x, y, z)");
  for (double v : p.position)
    if (!std::isfinite(v)) throw sdk::InvalidInput("frame.camera_pose.position is not finite");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
  return T;
}

void copy3(double* dst, const Eigen::Vector3d& v) {
  dst[0] = v.x();
  dst[1] = v.y();
  dst[2] = v.z();
}

checkout_status plan(void* self, const checkout_depth_frame* frame, checkout_grasp* out, uint32_t capacity,
                     uint32_t* count) {
  return sdk::guard(self, [&] {
    if (!count) throw sdk::InvalidInput("plan: count is NULL");
    *count = 0;
    if (!frame) throw sdk::InvalidInput("plan: frame is NULL");
    if (capacity > 0 && !out) throw sdk::InvalidInput("plan: out is NULL with capacity > 0");
    auto& inst = sdk::self_as<PlannerInstance>(self);
    DepthFrameView view;
    view.width = static_cast<int>(frame->width);
    view.height = static_cast<int>(frame->height);
    view.xyz = frame->xyz;
    view.intrinsics = {frame->intrinsics.fx, frame->intrinsics.fy, frame->intrinsics.cx, frame->intrinsics.cy};
    view.camera_pose = camera_pose(frame->camera_pose);
    std::vector<Grasp> grasps;
    try {
      grasps = inst.planner.plan(view);
    } catch (const std::invalid_argument& e) {
      inst.last_report = inst.planner.last_report_json();
      throw sdk::InvalidInput(e.what());
    }
    inst.last_report = inst.planner.last_report_json();
    const uint32_t n = std::min<uint32_t>(capacity, static_cast<uint32_t>(grasps.size()));
    for (uint32_t i = 0; i < n; ++i) {
      const Grasp& g = grasps[i];
      checkout_grasp& o = out[i];
      o = checkout_grasp{};
      copy3(o.pose.position, g.position);
      o.pose.orientation[0] = g.orientation.w();
      o.pose.orientation[1] = g.orientation.x();
      o.pose.orientation[2] = g.orientation.y();
      o.pose.orientation[3] = g.orientation.z();
      copy3(o.approach, g.approach);
      copy3(o.closing, g.closing);
      o.spread = g.spread;
      o.grasp_depth = g.grasp_depth;
      o.score = g.score;
      for (int c = 0; c < 2; ++c) {
        copy3(o.contact[c], g.contact[c]);
        o.contact_px[c][0] = g.contact_px[c][0];
        o.contact_px[c][1] = g.contact_px[c][1];
      }
      copy3(o.pregrasp, g.pregrasp);
      o.collision_free = g.collision_free ? 1 : 0;
    }
    *count = n;
    return CHECKOUT_OK;
  });
}

const checkout_grasp_planner_ops kOps = {&plan};

const checkout_plugin kDescriptor = {
    CHECKOUT_ABI_MAJOR,
    CHECKOUT_ABI_MINOR,
    sizeof(checkout_plugin),
    CHECKOUT_KIND_GRASP_PLANNER,
    "grasp_klingbeil",
    "0.1.0",
    &sdk::create_guarded<PlannerInstance>,
    &sdk::destroy_instance,
    &sdk::last_error_of,
    &sdk::last_report_of,
    &kOps,
    nullptr,
    nullptr,
};

}  // namespace
}  // namespace checkout::grasp_klingbeil

// Always hands out the descriptor: the host compares abi_major and names both
// versions when they differ.
extern "C" CHECKOUT_EXPORT const checkout_plugin* checkout_plugin_entry(uint32_t /*host_abi_major*/) {
  return &checkout::grasp_klingbeil::kDescriptor;
}
