// The picture of a plan: the frame with each grasp's contacts and closing line,
// numbered by rank.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_H_

#include <string>
#include <vector>

#include "frame_io.h"
#include "planner.h"

namespace checkout::grasp_klingbeil {

/// Writes a PNG of `frame` (its colour image, else its depth in grey) with the
/// grasps drawn: rank 1 in green, the rest in yellow, colliding ones in red; a
/// title line says `caption`. With the plan's `report` (and the `config` it was
/// planned with) the table found in the frame is tinted blue (points within
/// plane_distance_threshold of it), the workspace outline drawn in cyan and a
/// second line states the plane, or that none was found, and whether every
/// grasp collides.
/// @throws FrameError when the PNG cannot be written.
void write_overlay_png(const std::string& path, const LoadedFrame& frame,
                       const std::vector<Grasp>& grasps, const std::string& caption = "",
                       const PlanReport* report = nullptr, const PlannerConfig* config = nullptr);

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_H_
