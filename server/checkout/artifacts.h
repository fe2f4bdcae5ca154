// Pictures a person would rather see than numbers: the depth frame with the
// planned grasps drawn on it, and the crop of each barcode read.
#ifndef CHECKOUT_SERVER_CHECKOUT_ARTIFACTS_H_
#define CHECKOUT_SERVER_CHECKOUT_ARTIFACTS_H_

#include <filesystem>
#include <string>
#include <vector>

#include "checkout/plugin.h"

namespace checkout::runner {

/// The registered intensity image (or, without one, the depth image: near = warm
/// colours, no depth = black) with every grasp's two
/// contacts and closing line, numbered by rank; `chosen` (an index, or -1) is drawn
/// thick. Returns PNG bytes.
std::string render_grasp_overlay(const checkout_depth_frame& frame, const std::vector<checkout_grasp>& grasps,
                                 int chosen);

/// The part of `image` inside the read's corners, with a margin, as PNG bytes
/// (the whole image, scaled down, when the corners are degenerate).
std::string render_barcode_crop(const checkout_color_image& image, const checkout_barcode& read);

/// A whole colour view, scaled by `scale` (1 or outside (0, 1): full size), as
/// PNG bytes: what the camera saw when no barcode read.
std::string render_view(const checkout_color_image& image, double scale);

/// Folder of one checkout's artifacts under `root`, created if missing (when it
/// cannot be, write_artifact into it fails).
std::filesystem::path artifact_folder(const std::filesystem::path& root, const std::string& checkout_id);

/// Writes `bytes` to folder/name atomically (temp file + rename). A picture is
/// not worth a checkout: on failure (a full disk, a folder that cannot be made)
/// it returns false and logs to stderr instead of throwing with an item in hand.
bool write_artifact(const std::filesystem::path& folder, const std::string& name, const std::string& bytes) noexcept;

}  // namespace checkout::runner

#endif  // CHECKOUT_SERVER_CHECKOUT_ARTIFACTS_H_
