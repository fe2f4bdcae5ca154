// checkout-grasp: runs the grasp planner on a depth file and prints the grasps.
#include <charconv>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "frame_io.h"
#include "grasp_json.h"
#include "overlay.h"
#include "planner.h"

namespace gk = checkout::grasp_klingbeil;

namespace {

constexpr const char* kUsage =
    "usage: checkout-grasp --input scene.pcd|depth.png|depth.tif [--intrinsics fx,fy,cx,cy] [--top N]\n"
    "                      [--seed S] [--threads T] [--json out.json] [--png overlay.png]\n"
    "  PCD clouds must be organized (intrinsics are fitted to the points when not given);\n"
    "  a 16-bit PNG is depth in mm, a 32-bit float TIFF depth in m, both need --intrinsics.\n";

struct Args {
  std::string input, json, png;
  std::optional<gk::Intrinsics> intrinsics;
  std::optional<int> top, threads;
  std::optional<uint64_t> seed;
};

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <class T>
T parse_number(const std::string& flag, const std::string& text) {
  T value{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size())
    throw UsageError(flag + ": not a number: '" + text + "'");
  return value;
}

gk::Intrinsics parse_intrinsics(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string part;
  while (std::getline(ss, part, ',')) v.push_back(parse_number<double>("--intrinsics", part));
  if (v.size() != 4 || !(v[0] > 0) || !(v[1] > 0))
    throw UsageError("--intrinsics: need fx,fy,cx,cy with fx, fy > 0");
  return {v[0], v[1], v[2], v[3]};
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (i + 1 >= argc) throw UsageError(flag + ": missing value (or unknown option)");
    const std::string value = argv[++i];
    if (flag == "--input") a.input = value;
    else if (flag == "--json") a.json = value;
    else if (flag == "--png") a.png = value;
    else if (flag == "--intrinsics") a.intrinsics = parse_intrinsics(value);
    else if (flag == "--top") a.top = parse_number<int>(flag, value);
    else if (flag == "--threads") a.threads = parse_number<int>(flag, value);
    else if (flag == "--seed") a.seed = parse_number<uint64_t>(flag, value);
    else throw UsageError("unknown option " + flag);
  }
  if (a.input.empty()) throw UsageError("--input is required");
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Args args = parse(argc, argv);
    gk::PlannerConfig config;
    if (args.top) config.top_n = *args.top;
    if (args.threads) config.threads = *args.threads;
    if (args.seed) config.seed = *args.seed;
    gk::Planner planner(config);
    const gk::LoadedFrame frame = gk::load_frame(args.input, args.intrinsics);
    const std::vector<gk::Grasp> grasps = planner.plan(frame.view());
    const std::string json = gk::plan_to_json(grasps, planner.last_report_json());
    if (!args.json.empty()) {
      std::ofstream f(args.json);
      f << json << "\n";
      if (!f) throw std::runtime_error(args.json + ": cannot write JSON");
    }
    if (!args.png.empty()) {
      gk::write_overlay_png(args.png, frame, grasps, args.input);
    }
    const auto& t = planner.last_report().times;
    std::printf("%zu grasps in %.1f ms (densify %.1f, normals %.1f, planar %.1f, robust %.1f, collision %.1f)\n",
                grasps.size(), t.total_ms, t.prepare_ms + t.densify_ms, t.normals_ms, t.planar_ms, t.robust_ms,
                t.collision_ms);
    for (size_t r = 0; r < grasps.size(); ++r) {
      const auto& g = grasps[r];
      std::printf("%2zu score %7.3f  pos (%.3f %.3f %.3f)  spread %.3f  depth %.3f  px (%.0f,%.0f)-(%.0f,%.0f)  %s\n",
                  r + 1, g.score, g.position.x(), g.position.y(), g.position.z(), g.spread, g.grasp_depth,
                  g.contact_px[0][0], g.contact_px[0][1], g.contact_px[1][0], g.contact_px[1][1],
                  g.collision_free ? "free" : "COLLIDES");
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
