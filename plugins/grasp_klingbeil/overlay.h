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
/// title line says `caption`.
/// @throws FrameError when the PNG cannot be written.
void write_overlay_png(const std::string& path, const LoadedFrame& frame, const std::vector<Grasp>& grasps,
                       const std::string& caption = "");

}  // namespace checkout::grasp_klingbeil

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_H_
