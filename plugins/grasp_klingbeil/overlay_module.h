// The overlay module's entry point (overlay_module.cc): write_overlay_png's
// signature, loaded by name with dlopen/dlsym.
#ifndef CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_MODULE_H_
#define CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_MODULE_H_

#include <string>
#include <vector>

#include "frame_io.h"
#include "planner.h"

namespace checkout::grasp_klingbeil {

/// The module's file name, found through checkout-grasp's run path.
inline constexpr const char* kOverlayModule = "libgrasp_klingbeil_overlay.so";
/// The entry point's symbol and type (same arguments as write_overlay_png).
inline constexpr const char* kOverlaySymbol = "checkout_grasp_klingbeil_write_overlay";
using WriteOverlayFn = void (*)(const std::string&, const LoadedFrame&, const std::vector<Grasp>&,
                                const std::string&, const PlanReport*, const PlannerConfig*);

}  // namespace checkout::grasp_klingbeil

extern "C" void checkout_grasp_klingbeil_write_overlay(
    const std::string& path, const checkout::grasp_klingbeil::LoadedFrame& frame,
    const std::vector<checkout::grasp_klingbeil::Grasp>& grasps, const std::string& caption,
    const checkout::grasp_klingbeil::PlanReport* report,
    const checkout::grasp_klingbeil::PlannerConfig* config);

#endif  // CHECKOUT_PLUGINS_GRASP_KLINGBEIL_OVERLAY_MODULE_H_
