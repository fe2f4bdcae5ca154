// checkout-grasp-eval: plans on every .pcd of a folder and prints the per-scene
// table of where the grasps land (the "Done when" numbers), with overlay PNGs.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "frame_io.h"
#include "overlay.h"
#include "planner.h"
#include "scene_check.h"

namespace fs = std::filesystem;
namespace gk = checkout::grasp_klingbeil;

int main(int argc, char** argv) {
  try {
    std::string dir = "../shared/data/scenes", out_dir, config_arg = "{}";
    std::optional<std::vector<double>> workspace;
    std::optional<Eigen::Isometry3d> camera_pose;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--out" && i + 1 < argc)
        out_dir = argv[++i];
      else if (a == "--config" && i + 1 < argc)
        config_arg = argv[++i];
      else if (a == "--workspace" && i + 1 < argc)
        workspace = gk::parse_numbers(a, argv[++i], 6);
      else if (a == "--camera-pose" && i + 1 < argc)
        camera_pose = gk::parse_camera_pose(argv[++i]);
      else if (a == "--help") {
        std::printf(
            "usage: checkout-grasp-eval [scene_dir] [--out png_dir] [--config JSON|FILE]\n"
            "                           [--workspace xmin,ymin,zmin,xmax,ymax,zmax] [--camera-pose "
            "x,y,z,qw,qx,qy,qz|FILE]\n"
            "  plans on every .pcd of scene_dir (one pose for all, default none: the table is "
            "found in each\n"
            "  frame) and prints the per-scene table; --out writes overlay PNGs (table blue, "
            "workspace cyan).\n");
        return 0;
      } else if (a.rfind("--", 0) == 0) {
        throw gk::UsageError("unknown option or missing value: " + a);
      } else
        dir = a;
    }
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".pcd") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw std::runtime_error(dir + ": no .pcd files");
    if (!out_dir.empty()) fs::create_directories(out_dir);

    gk::PlannerConfig config = gk::parse_config(config_arg);
    if (workspace) config.workspace = *workspace;
    gk::Planner planner(config);
    int tables = 0;
    int labelled = 0, labelled_top1 = 0, top1_on_object = 0, top5_total = 0, top5_on = 0;
    int labelled_top5_total = 0, labelled_top5_same = 0, grasps_total = 0, grasps_free = 0;
    int top1_free = 0, claim_checked = 0, claim_free = 0, finger_hits = 0, palm_hits = 0;
    std::printf(
        "| scene | truth | table (inliers) | grasps | top-1 contacts (object ids) | top-1 on "
        "object | top-1 same object | top-1 view | top-1 free | top-5 on object | collision-free | "
        "wall ms | cpu ms |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const fs::path& p : files) {
      const gk::LoadedFrame frame = gk::load_frame(p.string(), std::nullopt);
      const gk::SceneTruth truth = gk::scene_truth(frame);
      gk::DepthFrameView view = frame.view();
      if (camera_pose) view.camera_pose = *camera_pose;
      const std::vector<gk::Grasp> grasps = planner.plan(view);
      const gk::PlanReport& rep = planner.last_report();
      tables += rep.plane_estimated;
      char table[48] = "none";
      if (camera_pose)
        std::snprintf(table, sizeof table, "pose given");
      else if (rep.plane_estimated)
        std::snprintf(table, sizeof table, "yes (%.0f %%)", 100 * rep.support.inlier_share);
      const double ms = planner.last_report().times.total_ms;
      const double cpu_ms = planner.last_report().times.cpu_ms;
      claim_checked += planner.last_report().claim_checked;
      claim_free += planner.last_report().claim_free;
      int on5 = 0, n5 = 0, same5 = 0, free_n = 0;
      for (size_t r = 0; r < grasps.size(); ++r) {
        free_n += grasps[r].collision_free;
        const int min_points = planner.config().collision_min_points;
        finger_hits += grasps[r].points_in_boxes[0] >= min_points ||
                       grasps[r].points_in_boxes[1] >= min_points;
        palm_hits += grasps[r].points_in_boxes[2] >= min_points;
        if (r >= 5) continue;
        const gk::GraspCheck c = gk::check_grasp(truth, frame, grasps[r]);
        ++n5;
        on5 += c.on_object;
        same5 += c.same_object;
      }
      grasps_total += static_cast<int>(grasps.size());
      grasps_free += free_n;
      top5_total += n5;
      top5_on += on5;
      std::string ids = "-", on = "no", same = truth.from_labels ? "no" : "n/a";
      if (!grasps.empty()) {
        const gk::GraspCheck c = gk::check_grasp(truth, frame, grasps[0]);
        ids = std::to_string(c.object[0]) + "," + std::to_string(c.object[1]);
        on = c.on_object ? "yes" : "no";
        top1_on_object += c.on_object;
        top1_free += grasps[0].collision_free;
        if (truth.from_labels) {
          same = c.same_object ? "yes" : "no";
          labelled_top1 += c.same_object;
        }
      }
      if (truth.from_labels) {
        ++labelled;
        labelled_top5_total += n5;
        labelled_top5_same += same5;
      }
      const char* view1 = grasps.empty()                              ? "-"
                          : grasps[0].view == gk::GraspView::kTopDown ? "top_down"
                                                                      : "camera";
      const char* free1 = grasps.empty() ? "-" : grasps[0].collision_free ? "yes" : "no";
      std::printf(
          "| %s | %s | %s | %zu | %s | %s | %s | %s | %s | %d/%d | %d/%zu | %.1f | %.1f |\n",
          p.filename().c_str(), truth.from_labels ? "labels" : "planes", table, grasps.size(),
          ids.c_str(), on.c_str(), same.c_str(), view1, free1, on5, n5, free_n, grasps.size(), ms,
          cpu_ms);
      if (!out_dir.empty()) {
        gk::write_overlay_png((fs::path(out_dir) / (p.stem().string() + ".png")).string(), frame,
                              grasps, p.filename().string(), &rep, &planner.config());
      }
    }
    std::printf(
        "\nscenes %zu: top-1 on an object %d/%zu; labelled (mOSD) top-1 both contacts on one "
        "object %d/%d; "
        "top-5 on objects %d/%d (%.1f %%), labelled top-5 on one object %d/%d (%.1f %%)\n",
        files.size(), top1_on_object, files.size(), labelled_top1, labelled, top5_on, top5_total,
        top5_total ? 100.0 * top5_on / top5_total : 0.0, labelled_top5_same, labelled_top5_total,
        labelled_top5_total ? 100.0 * labelled_top5_same / labelled_top5_total : 0.0);
    std::printf("table found in %d/%zu frames\n", tables, files.size());
    std::printf(
        "region-shape claim: %d/%d of the top-n grasps by J_G alone are collision-free (%.1f %%)\n",
        claim_free, claim_checked, claim_checked ? 100.0 * claim_free / claim_checked : 0.0);
    std::printf(
        "returned grasps collision-free: %d/%d, top-1 %d/%zu; a finger box hit in %d, the palm box "
        "in %d\n",
        grasps_free, grasps_total, top1_free, files.size(), finger_hits, palm_hits);
    return 0;
  } catch (const gk::UsageError& e) {
    std::fprintf(stderr, "checkout-grasp-eval: %s (see --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "checkout-grasp-eval: %s\n", e.what());
    return 1;
  }
}
