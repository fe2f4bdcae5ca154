// JSON form of planned grasps (the command-line tool's output).
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRASP_JSON_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRASP_JSON_H_

#include <string>
#include <vector>

#include "planner.h"

namespace checkout::grasp_klingbeil {

/// {"grasps": [...best first...], "timings_ms": {...}, "counts": {...}}; each grasp
/// has position, orientation (w,x,y,z), spread, grasp_depth, score, approach,
/// closing, contacts (3D), contacts_px, pregrasp, collision_free.
std::string plan_to_json(const std::vector<Grasp>& grasps, const std::string& report_json);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_GRASP_JSON_H_
