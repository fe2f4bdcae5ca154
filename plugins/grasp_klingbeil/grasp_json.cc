#include "grasp_json.h"

#include <nlohmann/json.hpp>

namespace checkout::grasp_klingbeil {
namespace {

nlohmann::json v3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string plan_to_json(const std::vector<Grasp>& grasps, const std::string& report_json) {
  nlohmann::json out = nlohmann::json::parse(report_json);
  nlohmann::json list = nlohmann::json::array();
  int rank = 1;
  for (const Grasp& g : grasps) {
    list.push_back({{"rank", rank++},
                    {"position", v3(g.position)},
                    {"orientation", {g.orientation.w(), g.orientation.x(), g.orientation.y(), g.orientation.z()}},
                    {"spread", g.spread},
                    {"grasp_depth", g.grasp_depth},
                    {"score", g.score},
                    {"approach", v3(g.approach)},
                    {"closing", v3(g.closing)},
                    {"contacts", {v3(g.contact[0]), v3(g.contact[1])}},
                    {"contacts_px", {{g.contact_px[0][0], g.contact_px[0][1]}, {g.contact_px[1][0], g.contact_px[1][1]}}},
                    {"pregrasp", v3(g.pregrasp)},
                    {"collision_free", g.collision_free},
                    {"points_in_boxes", g.points_in_boxes},
                    {"search_angle_deg", g.search_angle_deg},
                    {"closing_level", g.closing_level},
                    {"view", g.view == GraspView::kTopDown ? "top_down" : "camera"},
                    {"centre_offset", g.centre_offset},
                    {"points_in_unseen", g.points_in_unseen},
                    {"clear_of_unseen", g.clear_of_unseen}});
  }
  out["grasps"] = list;
  return out.dump(2);
}

}  // namespace checkout::grasp_klingbeil
