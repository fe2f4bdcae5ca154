// write_overlay_png behind a C symbol, for checkout-grasp to load with dlopen
// only when a picture is asked for (the module links OpenCV; the tool does not).
#include "overlay_module.h"
#include "overlay.h"

extern "C" void checkout_grasp_klingbeil_write_overlay(
    const std::string& path, const checkout::grasp_klingbeil::LoadedFrame& frame,
    const std::vector<checkout::grasp_klingbeil::Grasp>& grasps, const std::string& caption,
    const checkout::grasp_klingbeil::PlanReport* report,
    const checkout::grasp_klingbeil::PlannerConfig* config) {
  checkout::grasp_klingbeil::write_overlay_png(path, frame, grasps, caption, report, config);
}
