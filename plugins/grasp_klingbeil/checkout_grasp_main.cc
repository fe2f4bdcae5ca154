// checkout-grasp: runs the grasp planner on a depth file and prints the grasps.
#include <dlfcn.h>
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "cli_args.h"
#include "frame_io.h"
#include "grasp_json.h"
#include "overlay_module.h"
#include "planner.h"

namespace gk = checkout::grasp_klingbeil;
using gk::UsageError;

namespace {

constexpr const char* kUsage =
    "usage: checkout-grasp --input scene.pcd|depth.png|depth.tif [--intrinsics fx,fy,cx,cy]\n"
    "                      [--camera-pose x,y,z,qw,qx,qy,qz|pose.json] [--config "
    "JSON|config.json]\n"
    "                      [--workspace xmin,ymin,zmin,xmax,ymax,zmax] [--top N] [--seed S] "
    "[--threads T]\n"
    "                      [--json out.json] [--png overlay.png]\n"
    "  PCD clouds must be organized (intrinsics are fitted to the points when not given);\n"
    "  a 16-bit PNG is depth in mm, a 32-bit float TIFF depth in m, both need --intrinsics.\n"
    "  --camera-pose: the camera optical frame in the robot base frame (z up); a JSON file holds\n"
    "    {\"position\": [x, y, z], \"orientation\": [w, x, y, z]}. Without it the table is looked "
    "for\n"
    "    in the frame and grasps are given in the camera frame.\n"
    "  --config: planner keys (plugins/grasp_klingbeil/README.md), as JSON text or a file.\n"
    "  --workspace: grasps only on items inside this box, in the base frame (the camera frame\n"
    "    without --camera-pose); default the table's extent as seen.\n"
    "  The PNG shows the table (blue), the workspace (cyan) and the grasps by rank (1 green,\n"
    "  others yellow, colliding red).\n";

struct Args {
  std::string input, json, png, config;
  std::optional<gk::Intrinsics> intrinsics;
  std::optional<Eigen::Isometry3d> camera_pose;
  std::optional<std::vector<double>> workspace;
  std::optional<int> top, threads;
  std::optional<uint64_t> seed;
};

template <class T>
T parse_number(const std::string& flag, const std::string& text) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw UsageError(flag + ": not a number: '" + text + "'");
  return value;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::fwrite(kUsage, 1, std::char_traits<char>::length(kUsage), stdout);
      std::exit(0);
    }
    if (i + 1 >= argc) throw UsageError(flag + ": missing value (or unknown option)");
    const std::string value = argv[++i];
    if (flag == "--input")
      a.input = value;
    else if (flag == "--json")
      a.json = value;
    else if (flag == "--png")
      a.png = value;
    else if (flag == "--config")
      a.config = value;
    else if (flag == "--intrinsics") {
      const std::vector<double> v = gk::parse_numbers(flag, value, 4);
      if (!(v[0] > 0) || !(v[1] > 0))
        throw UsageError("--intrinsics: need fx,fy,cx,cy with fx, fy > 0");
      a.intrinsics = gk::Intrinsics{v[0], v[1], v[2], v[3]};
    } else if (flag == "--camera-pose")
      a.camera_pose = gk::parse_camera_pose(value);
    else if (flag == "--workspace")
      a.workspace = gk::parse_numbers(flag, value, 6);
    else if (flag == "--top")
      a.top = parse_number<int>(flag, value);
    else if (flag == "--threads")
      a.threads = parse_number<int>(flag, value);
    else if (flag == "--seed")
      a.seed = parse_number<uint64_t>(flag, value);
    else
      throw UsageError("unknown option " + flag);
  }
  if (a.input.empty()) throw UsageError("--input is required");
  return a;
}

const char* view_name(gk::GraspView v) {
  return v == gk::GraspView::kTopDown ? "top_down" : "camera";
}

// Draws the overlay through the module, loaded only now: the tool itself does
// not link OpenCV (issue 15: ~20 ms of loading in every process).
void write_overlay(const std::string& path, const gk::LoadedFrame& frame,
                   const std::vector<gk::Grasp>& grasps, const std::string& caption,
                   const gk::PlanReport& report, const gk::PlannerConfig& config) {
  void* module = dlopen(gk::kOverlayModule, RTLD_NOW | RTLD_LOCAL);
  if (!module)
    throw std::runtime_error(std::string("--png: cannot load the overlay module: ") + dlerror());
  const auto draw = reinterpret_cast<gk::WriteOverlayFn>(dlsym(module, gk::kOverlaySymbol));
  if (!draw)
    throw std::runtime_error(std::string("--png: overlay module without its entry point: ") +
                             dlerror());
  draw(path, frame, grasps, caption, &report, &config);
}

// A one-shot process first-touches every buffer it uses (the cloud, each stage's
// images), and a fresh 4 KB page costs more than the planning does with it (issue
// 15: ~4 ms per MB in the 2-core test VM, 3,300 faults per DEV frame). So the
// heap is grown once, by kHeapPad, and that span is backed by 2 MB pages where
// the kernel has them (transparent huge pages in "madvise" mode, Debian's
// default): a DEV frame then takes about a third of the faults. Freed buffers
// stay in the heap for the next stage instead of going back to the kernel, and
// the planner's threads allocate from the same heap. Where the kernel refuses
// the advice, nothing changes but the speed.
void use_one_huge_page_heap() {
  constexpr size_t kHeapPad = 64 << 20, kHuge = 2 << 20;
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_TOP_PAD, kHeapPad);
  // volatile: the compiler may drop a malloc/free pair it can see whole.
  void* volatile grow = malloc(kHuge);
  const auto first = reinterpret_cast<uintptr_t>(grow);
  const auto end = reinterpret_cast<uintptr_t>(sbrk(0));
  free(grow);
  const uintptr_t lo = (first + kHuge - 1) & ~(kHuge - 1), hi = end & ~(kHuge - 1);
  if (hi <= lo || madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE) != 0) return;
  // The heap's head below the first 2 MB boundary would be 4 KB pages: hold it
  // with a block that is never touched (so never backed) nor freed.
  if (lo - first > 64) {
    void* volatile head = malloc(lo - first - 32);
    (void)head;
  }
}

}  // namespace

int main(int argc, char** argv) {
  use_one_huge_page_heap();
  try {
    const Args args = parse(argc, argv);
    gk::PlannerConfig config =
        args.config.empty() ? gk::PlannerConfig{} : gk::parse_config(args.config);
    if (args.top) config.top_n = *args.top;
    if (args.threads) config.threads = *args.threads;
    if (args.seed) config.seed = *args.seed;
    if (args.workspace) config.workspace = *args.workspace;
    gk::Planner planner(config);
    // Colour only for the overlay's background.
    const gk::LoadedFrame frame = gk::load_frame(args.input, args.intrinsics, !args.png.empty());
    gk::DepthFrameView view = frame.view();
    if (args.camera_pose) view.camera_pose = *args.camera_pose;
    const std::vector<gk::Grasp> grasps = planner.plan(view);
    const gk::PlanReport& rep = planner.last_report();
    const std::string json = gk::plan_to_json(grasps, planner.last_report_json());
    if (!args.json.empty()) {
      std::ofstream f(args.json);
      f << json << "\n";
      if (!f) throw std::runtime_error(args.json + ": cannot write JSON");
    }
    if (!args.png.empty())
      write_overlay(args.png, frame, grasps, args.input, rep, planner.config());

    const char* frame_name = args.camera_pose ? "base frame" : "camera frame";
    if (args.camera_pose) {
      std::printf("camera pose given: planning in the base frame\n");
    } else if (rep.plane_estimated) {
      const auto& n = rep.support.plane.normal;
      std::printf(
          "table found: normal (%.3f %.3f %.3f), camera %.3f m above it, %.0f %% of the "
          "points%s%s\n",
          n.x(), n.y(), n.z(), rep.support.plane.offset, 100 * rep.support.inlier_share,
          rep.support.note.empty() ? "" : "; ", rep.support.note.c_str());
    } else {
      std::printf("%s: camera view only\n",
                  rep.support.note.empty() ? "support plane off" : rep.support.note.c_str());
    }
    const auto& t = rep.times;
    std::printf(
        "%zu grasps in %.1f ms (plane %.1f, top-down render %.1f, views: camera %.1f, top-down "
        "%.1f; stages "
        "summed: prepare+densify %.1f, normals %.1f, planar %.1f, robust %.1f, collision %.1f; cpu "
        "%.1f)\n",
        grasps.size(), t.total_ms, t.plane_ms, t.render_ms, t.camera_view_ms, t.top_down_view_ms,
        t.prepare_ms + t.densify_ms, t.normals_ms, t.planar_ms, t.robust_ms, t.collision_ms,
        t.cpu_ms);
    if (rep.all_colliding)
      std::printf(
          "every grasp collides with the scene by the gripper model: none is safe to execute as "
          "is\n");
    std::printf("grasps (%s): rank, view, collision, position, closing axis, spread, contacts px\n",
                frame_name);
    for (size_t r = 0; r < grasps.size(); ++r) {
      const auto& g = grasps[r];
      std::printf(
          "%2zu %-8s %-8s pos (%.3f %.3f %.3f)  closing (%.2f %.2f %.2f)  spread %.3f  px "
          "(%.0f,%.0f)-(%.0f,%.0f)\n",
          r + 1, view_name(g.view), g.collision_free ? "free" : "COLLIDES", g.position.x(),
          g.position.y(), g.position.z(), g.closing.x(), g.closing.y(), g.closing.z(), g.spread,
          g.contact_px[0][0], g.contact_px[0][1], g.contact_px[1][0], g.contact_px[1][1]);
    }
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "checkout-grasp: %s (see --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "checkout-grasp: %s\n", e.what());
    return 1;
  }
}
