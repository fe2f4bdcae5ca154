#include "plugin_host/isolated_plugins.h"

#include <cmath>
#include <cstring>
#include <initializer_list>

#include "plugin_host/plugin_host.h"

namespace checkout::host {

using wire::Op;

int IsolationOptions::timeout_for(const std::string& op) const {
  if (auto it = timeout_ms.find(op); it != timeout_ms.end()) return it->second;
  return op == "create" ? std::max(default_timeout_ms, 60000) : default_timeout_ms;
}

namespace {

bool finite(std::initializer_list<double> xs) {
  for (double x : xs)
    if (!std::isfinite(x)) return false;
  return true;
}
template <size_t N>
bool finite(const double (&a)[N]) {
  for (double x : a)
    if (!std::isfinite(x)) return false;
  return true;
}

bool pose_ok(const checkout_pose& p) { return finite(p.position) && finite(p.orientation); }

// The text of a fixed field, if it has a NUL and is UTF-8.
bool text_ok(const char* field, size_t size) {
  const auto t = wire::fixed_text(field, size);
  return t && wire::valid_utf8(*t);
}

// Why a grasp is not a grasp, or "".
std::string grasp_problem(const checkout_grasp& g) {
  if (!pose_ok(g.pose) || !finite(g.approach) || !finite(g.closing) || !finite(g.pregrasp) ||
      !finite({g.spread, g.grasp_depth, g.score}) || !finite(g.contact[0]) ||
      !finite(g.contact[1]) || !finite(g.contact_px[0]) || !finite(g.contact_px[1]))
    return "a grasp with a non-finite number (NaN or infinity)";
  return "";
}

std::string barcode_problem(const checkout_barcode& b) {
  if (!text_ok(b.text, sizeof b.text) || !text_ok(b.symbology, sizeof b.symbology) ||
      !text_ok(b.gtin14, sizeof b.gtin14))
    return "a barcode whose text is not NUL-terminated UTF-8";
  for (const auto& c : b.corners)
    if (!finite(c)) return "a barcode with a non-finite corner";
  if (b.verdict < CHECKOUT_READ_ACCEPTED || b.verdict > CHECKOUT_READ_BAD_CHECK)
    return "a barcode with verdict " + std::to_string(b.verdict);
  return "";
}

}  // namespace

IsolatedPlugin::IsolatedPlugin(const std::filesystem::path& library, checkout_plugin_kind kind,
                               std::string config_json, IsolationOptions options)
    : library_(std::filesystem::absolute(library)),
      kind_(kind),
      config_(std::move(config_json)),
      options_(std::move(options)) {
  if (options_.worker.empty()) options_.worker = default_worker_path();
  try {
    if (!options_.arena) options_.arena = std::make_shared<SharedArena>();
  } catch (const std::exception& e) {
    throw PluginError("plugin " + library_.string() + ": " + e.what());
  }
  name_ = library_.stem().string();
  try {
    start();
  } catch (const WorkerFailure& e) {
    throw PluginError("plugin " + library_.string() + " (isolated): worker " + e.what());
  }
}

IsolatedPlugin::~IsolatedPlugin() = default;

pid_t IsolatedPlugin::worker_pid() const {
  std::lock_guard g(mu_);
  return worker_ && worker_->alive() ? worker_->pid() : -1;
}

bool IsolatedPlugin::kill_worker(const std::string& why) {
  std::lock_guard g(mu_);
  return worker_ && worker_->kill(why);
}

// Spawns a worker and creates the instance. Throws PluginError for a refusal
// (bad library, create failed: starting again will not help) and
// WorkerFailure when the worker itself failed.
void IsolatedPlugin::start() {
  auto w = std::make_unique<WorkerProcess>(
      WorkerSpec{options_.worker, library_.string(), std::string(kind_name(kind_))},
      *options_.arena);
  WorkerProcess* raw = w.get();
  {
    std::lock_guard g(mu_);
    worker_ = std::move(w);
  }
  ++starts_;
  const uint64_t seq = raw->next_seq();
  wire::Writer req(wire::kRequestMagic, Op::create, seq);
  req.str(config_);
  const std::vector<char> buf = raw->call(Op::create, seq, req, options_.timeout_for("create"));
  wire::Reader in(buf.data(), buf.size());
  const auto h = in.header();
  std::string error, report;
  if (!in.str(error) || !in.str(report))
    throw WorkerFailure(raw->discard("sent a malformed reply to create"));
  if (h->outcome != static_cast<uint32_t>(wire::Outcome::ok)) {
    raw->discard("refused");
    throw PluginError("plugin " + library_.string() + " (isolated): " + error);
  }
  std::string name, version;
  uint32_t minor = 0, signals = 0, push = 0, grip = 0;
  if (!in.str(name) || !in.str(version) || !in.pod(minor) || !in.pod(signals) || !in.pod(push) ||
      !in.pod(grip) || !wire::valid_utf8(name) || !wire::valid_utf8(version))
    throw WorkerFailure(raw->discard("sent a malformed reply to create"));
  name_ = name;
  version_ = version;
  has_gripper_signals_ = signals != 0;
  has_push_ = push != 0;
  has_set_grip_force_ = grip != 0;
  abi_minor_ = minor;
}

wire::Writer IsolatedPlugin::request(Op op) {
  // call() sets the seq.
  return wire::Writer(wire::kRequestMagic, op, 0);
}

IsolatedPlugin::Answer IsolatedPlugin::call(Op op, wire::Writer& request) {
  const std::string where = name_ + "." + wire::op_name(op) + ": ";
  WorkerProcess* w = nullptr;
  {
    std::lock_guard g(mu_);
    if (worker_ && worker_->alive()) w = worker_.get();
  }
  if (w == nullptr) {
    try {
      start();
    } catch (const WorkerFailure& e) {
      fail(where + "its worker could not be restarted: worker " + e.what(), true, false);
    } catch (const PluginError& e) {
      fail(where + "its worker could not be restarted: " + e.what(), true, false);
    }
    std::lock_guard g(mu_);
    w = worker_.get();
  }
  const uint64_t seq = w->next_seq();
  request.set_seq(seq);
  Answer a;
  try {
    a.buffer = w->call(op, seq, request, options_.timeout_for(wire::op_name(op)));
  } catch (const WorkerFailure& e) {
    fail(where + "worker " + e.what(), true, false);
  }
  a.in = wire::Reader(a.buffer.data(), a.buffer.size());
  const wire::Header h = *a.in.header();
  std::string error, report;
  if (!a.in.str(error) || !a.in.str(report)) garbage(op, "a reply without its error and report");
  if (!wire::valid_utf8(error) || !wire::valid_utf8(report))
    garbage(op, "last_error or last_report is not UTF-8");
  last_report_ = report.empty() ? "{}" : report;
  switch (static_cast<wire::Outcome>(h.outcome)) {
    case wire::Outcome::ok:
      return a;
    case wire::Outcome::plugin_status:
      if (h.status == CHECKOUT_ERR_FAULT)
        fail(where + "robot fault: " + (error.empty() ? "no detail" : error), false, true);
      fail(where + (error.empty() ? "failed with status " + std::to_string(h.status) : error),
           false, false);
    case wire::Outcome::garbage:
      garbage(op, error);
  }
  garbage(op, "outcome " + std::to_string(h.outcome));
}

void IsolatedPlugin::garbage(Op op, const std::string& what) {
  std::string end = "answered garbage (" + what + ")";
  {
    std::lock_guard g(mu_);
    if (worker_) end = worker_->discard(end);
  }
  fail(name_ + "." + wire::op_name(op) + ": worker " + end, true, false);
}

void IsolatedPlugin::fail(const std::string& message, bool, bool) const {
  throw PluginError(message);
}

// ---- planner ---------------------------------------------------------------

IsolatedGraspPlanner::IsolatedGraspPlanner(const std::filesystem::path& library,
                                           const std::string& config_json, IsolationOptions options)
    : IsolatedPlugin(library, CHECKOUT_KIND_GRASP_PLANNER, config_json, std::move(options)) {}

std::vector<checkout_grasp> IsolatedGraspPlanner::plan(const checkout_depth_frame& f,
                                                       uint32_t max_grasps) {
  const uint64_t n = uint64_t{f.width} * f.height;
  if (f.xyz == nullptr || n == 0) throw PluginError(name() + ".plan: an empty frame");
  wire::FrameRef ref{f.width,      f.height,      0,         wire::kNone, wire::kNone,
                     f.intrinsics, f.camera_pose, f.stamp_ns};
  auto xyz = arena().offset_of(f.xyz, n * 12);
  auto inten =
      f.intensity ? arena().offset_of(f.intensity, n) : std::optional<uint64_t>(wire::kNone);
  auto rgb = f.rgb ? arena().offset_of(f.rgb, n * 3) : std::optional<uint64_t>(wire::kNone);
  if (xyz && inten && rgb) {
    ref.xyz_offset = *xyz, ref.intensity_offset = *inten, ref.rgb_offset = *rgb;
  } else {
    // Not an isolated driver's frame (a file, an in-process driver): one copy.
    const wire::Region r = arena().region(SharedArena::kPlannerInput);
    const uint64_t need = n * 12 + (f.intensity ? n : 0) + (f.rgb ? n * 3 : 0);
    if (need > r.size)
      throw PluginError(
          name() + ".plan: a " + std::to_string(f.width) + "x" + std::to_string(f.height) +
          " frame does not fit the shared arena's region of " + std::to_string(r.size) + " bytes");
    char* at = arena().base() + r.offset;
    ref.xyz_offset = r.offset;
    std::memcpy(at, f.xyz, n * 12);
    uint64_t off = r.offset + n * 12;
    if (f.intensity) {
      std::memcpy(arena().base() + off, f.intensity, n);
      ref.intensity_offset = off;
      off += n;
    }
    if (f.rgb) {
      std::memcpy(arena().base() + off, f.rgb, n * 3);
      ref.rgb_offset = off;
    }
  }
  wire::Writer req = request(Op::plan);
  req.pod(ref).pod(max_grasps);
  Answer a = call(Op::plan, req);
  uint32_t count = 0;
  if (!a.in.pod(count)) garbage(Op::plan, "no count");
  const uint32_t cap = std::min(max_grasps, wire::kMaxResults);
  if (count > cap)
    garbage(Op::plan, std::to_string(count) + " grasps for a capacity of " + std::to_string(cap));
  std::vector<checkout_grasp> out(count);
  for (auto& g : out) {
    if (!a.in.pod(g)) garbage(Op::plan, "fewer grasps than its count");
    if (const std::string p = grasp_problem(g); !p.empty()) garbage(Op::plan, p);
  }
  return out;
}

// ---- reader ----------------------------------------------------------------

IsolatedBarcodeReader::IsolatedBarcodeReader(const std::filesystem::path& library,
                                             const std::string& config_json,
                                             IsolationOptions options)
    : IsolatedPlugin(library, CHECKOUT_KIND_BARCODE_READER, config_json, std::move(options)) {}

std::vector<checkout_barcode> IsolatedBarcodeReader::read(const checkout_color_image& img) {
  const uint64_t bytes = uint64_t{img.stride} * img.height;
  if (img.data == nullptr || bytes == 0) throw PluginError(name() + ".read: an empty image");
  wire::ImageRef ref{img.width, img.height, img.stride, img.format, 0};
  if (auto off = arena().offset_of(img.data, bytes)) {
    ref.offset = *off;
  } else {
    const wire::Region r = arena().region(SharedArena::kReaderInput);
    if (bytes > r.size)
      throw PluginError(name() + ".read: an image of " + std::to_string(bytes) +
                        " bytes does not fit the shared arena's region of " +
                        std::to_string(r.size));
    std::memcpy(arena().base() + r.offset, img.data, bytes);
    ref.offset = r.offset;
  }
  wire::Writer req = request(Op::read);
  req.pod(ref);
  Answer a = call(Op::read, req);
  uint32_t count = 0;
  if (!a.in.pod(count)) garbage(Op::read, "no count");
  if (count > wire::kMaxResults)
    garbage(Op::read,
            std::to_string(count) + " barcodes, more than " + std::to_string(wire::kMaxResults));
  std::vector<checkout_barcode> out(count);
  for (auto& b : out) {
    if (!a.in.pod(b)) garbage(Op::read, "fewer barcodes than its count");
    if (const std::string p = barcode_problem(b); !p.empty()) garbage(Op::read, p);
  }
  return out;
}

// ---- driver ----------------------------------------------------------------

IsolatedRobotDriver::IsolatedRobotDriver(const std::filesystem::path& library,
                                         const std::string& config_json, IsolationOptions options)
    : IsolatedPlugin(library, CHECKOUT_KIND_ROBOT_DRIVER, config_json, std::move(options)) {}

void IsolatedRobotDriver::fail(const std::string& message, bool broken, bool fault) const {
  if (broken || fault) throw DriverFault(message);
  throw PluginError(message);
}

checkout_grasp_outcome IsolatedRobotDriver::outcome_of(Op op, Answer& a) {
  checkout_grasp_outcome o{};
  if (!a.in.pod(o)) garbage(op, "no outcome");
  if (o.result < CHECKOUT_GRASP_HELD || o.result > CHECKOUT_GRASP_UNJUDGED)
    garbage(op, "grasp result " + std::to_string(o.result));
  if (!text_ok(o.message, sizeof o.message))
    garbage(op, "an outcome message that is not NUL-terminated UTF-8");
  return o;
}

checkout_depth_frame IsolatedRobotDriver::capture_scene() {
  const wire::Region region = arena().region(SharedArena::kDriverFrame);
  wire::Writer req = request(Op::capture_scene);
  req.pod(region);
  Answer a = call(Op::capture_scene, req);
  wire::FrameRef ref{};
  if (!a.in.pod(ref)) garbage(Op::capture_scene, "no frame");
  const uint64_t n = uint64_t{ref.width} * ref.height;
  if (n == 0 || !SharedArena::inside(region, ref.xyz_offset, n * 12) ||
      (ref.intensity_offset != wire::kNone &&
       !SharedArena::inside(region, ref.intensity_offset, n)) ||
      (ref.rgb_offset != wire::kNone && !SharedArena::inside(region, ref.rgb_offset, n * 3)))
    garbage(Op::capture_scene, "a frame outside its region of the arena");
  if (!finite({ref.intrinsics.fx, ref.intrinsics.fy, ref.intrinsics.cx, ref.intrinsics.cy}) ||
      !pose_ok(ref.camera_pose))
    garbage(Op::capture_scene, "non-finite intrinsics or camera pose");
  checkout_depth_frame f{};
  f.width = ref.width;
  f.height = ref.height;
  f.xyz = reinterpret_cast<const float*>(arena().base() + ref.xyz_offset);
  if (ref.intensity_offset != wire::kNone)
    f.intensity = reinterpret_cast<const uint8_t*>(arena().base() + ref.intensity_offset);
  if (ref.rgb_offset != wire::kNone)
    f.rgb = reinterpret_cast<const uint8_t*>(arena().base() + ref.rgb_offset);
  f.intrinsics = ref.intrinsics;
  f.camera_pose = ref.camera_pose;
  f.stamp_ns = ref.stamp_ns;
  return f;
}

checkout_grasp_outcome IsolatedRobotDriver::execute_grasp(const checkout_grasp& grasp) {
  wire::Writer req = request(Op::execute_grasp);
  req.pod(grasp);
  Answer a = call(Op::execute_grasp, req);
  return outcome_of(Op::execute_grasp, a);
}

checkout_grasp_outcome IsolatedRobotDriver::lift() {
  wire::Writer req = request(Op::lift);
  Answer a = call(Op::lift, req);
  return outcome_of(Op::lift, a);
}

checkout_color_image IsolatedRobotDriver::present(double wrist_angle, int32_t presentation,
                                                  checkout_grasp_outcome* held) {
  require_presentation(presentation, has_tilted_present(), name());
  const wire::Region region = arena().region(SharedArena::kDriverImage);
  wire::Writer req = request(Op::present);
  req.pod(wrist_angle).pod(presentation).pod(region);
  Answer a = call(Op::present, req);
  wire::ImageRef ref{};
  if (!a.in.pod(ref)) garbage(Op::present, "no image");
  if (ref.width == 0 || ref.height == 0 ||
      (ref.format != CHECKOUT_PIXEL_GRAY8 && ref.format != CHECKOUT_PIXEL_RGB8) ||
      uint64_t{ref.stride} < uint64_t{ref.width} * ref.format ||
      !SharedArena::inside(region, ref.offset, uint64_t{ref.stride} * ref.height))
    garbage(Op::present, "a malformed image or one outside its region of the arena");
  const checkout_grasp_outcome h = outcome_of(Op::present, a);
  if (held) *held = h;
  return {ref.width, ref.height, ref.stride, static_cast<checkout_pixel_format>(ref.format),
          reinterpret_cast<const uint8_t*>(arena().base() + ref.offset)};
}

checkout_grasp_outcome IsolatedRobotDriver::place_back() {
  wire::Writer req = request(Op::place_back);
  Answer a = call(Op::place_back, req);
  return outcome_of(Op::place_back, a);
}

void IsolatedRobotDriver::drop_in_bag() {
  wire::Writer req = request(Op::drop_in_bag);
  call(Op::drop_in_bag, req);
}

bool IsolatedRobotDriver::table_empty() {
  wire::Writer req = request(Op::table_empty);
  Answer a = call(Op::table_empty, req);
  int32_t empty = 0;
  if (!a.in.pod(empty)) garbage(Op::table_empty, "no answer");
  return empty != 0;
}

checkout_gripper_signals IsolatedRobotDriver::gripper_signals() {
  if (!has_gripper_signals_)
    throw PluginError(name() + ".gripper_signals: not provided by this driver");
  wire::Writer req = request(Op::gripper_signals);
  Answer a = call(Op::gripper_signals, req);
  checkout_gripper_signals s{};
  if (!a.in.pod(s)) garbage(Op::gripper_signals, "no signals");
  if (!finite({s.opening_m, s.opening_min_m, s.effort_n, s.effort_min_n, s.wrist_force_max_n}) ||
      !finite(s.pad_force_n) || !finite(s.pad_force_min_n) || !finite(s.wrist_force_n))
    garbage(Op::gripper_signals, "a non-finite signal");
  if (!text_ok(s.motion_fault_message, sizeof s.motion_fault_message))
    garbage(Op::gripper_signals, "a motion fault message that is not NUL-terminated UTF-8");
  return s;
}

void IsolatedRobotDriver::push(const checkout_push& p) {
  if (!has_push_) throw PluginError(name() + ".push: not provided by this driver");
  wire::Writer req = request(Op::push);
  req.pod(p);
  call(Op::push, req);
}

double IsolatedRobotDriver::set_grip_force(double newtons) {
  if (!has_set_grip_force_)
    throw PluginError(name() + ".set_grip_force: not provided by this driver");
  wire::Writer req = request(Op::set_grip_force);
  req.pod(newtons);
  Answer a = call(Op::set_grip_force, req);
  double applied = 0;
  if (!a.in.pod(applied)) garbage(Op::set_grip_force, "no force");
  if (!std::isfinite(applied) || applied <= 0)
    garbage(Op::set_grip_force, "a force that is not finite and > 0");
  return applied;
}

void IsolatedRobotDriver::reset_scene(const std::string& scene_json) {
  if (scene_json.size() > wire::kMaxString)
    throw PluginError(name() + ".reset_scene: a scene of " + std::to_string(scene_json.size()) +
                      " bytes is more than an isolated driver takes (" +
                      std::to_string(wire::kMaxString) + ")");
  wire::Writer req = request(Op::reset_scene);
  req.str(scene_json);
  call(Op::reset_scene, req);
}

std::string IsolatedRobotDriver::status_json() {
  wire::Writer req = request(Op::status_json);
  Answer a = call(Op::status_json, req);
  std::string s;
  if (!a.in.str(s) || !wire::valid_utf8(s)) garbage(Op::status_json, "a status that is not UTF-8");
  return s.empty() ? "{}" : s;
}

}  // namespace checkout::host
